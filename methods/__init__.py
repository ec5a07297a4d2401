"""Method plugins, one file each; ``romeo_harness.run.plugins`` registers them by key.

A plugin imports only the evaluation core and its own internals (``methods/vo`` is the
VO engine library the DROID-VO and RoMeO-VO plugins share).
"""
