"""``python -m nicu_arm`` runs the command line."""

import sys

from nicu_arm.cli import main

sys.exit(main())
