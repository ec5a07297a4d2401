"""Dataset adapters, one file each; ``romeo_harness.run.plugins`` registers them by key.

An adapter imports only the evaluation core and its own internals.
"""
