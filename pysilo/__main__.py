"""`python -m pysilo`: the same as the `pysilo` command."""

import sys

from .cli import main

sys.exit(main())
