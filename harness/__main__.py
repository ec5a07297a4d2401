"""Entry point of ``python -m harness``."""

import sys

from romeo_harness.cli import main

sys.exit(main())
