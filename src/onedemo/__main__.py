"""``python -m onedemo`` runs the command line."""

import sys

from onedemo.cli import main

sys.exit(main())
