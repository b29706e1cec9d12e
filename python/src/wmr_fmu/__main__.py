"""`python -m wmr_fmu`: see `wmr_fmu.cli`."""

import sys

from .cli import main

sys.exit(main())
