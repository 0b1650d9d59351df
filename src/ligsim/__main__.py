"""``python -m ligsim`` runs the command line."""

import sys

from ligsim.cli import main

sys.exit(main())
