"""``python -m lyapcert``: the same command line as ``lyapcert``."""

import sys

from lyapcert.cli import main

sys.exit(main())
