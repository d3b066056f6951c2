"""``python -m harvest_bt`` runs the command line."""

import sys

from harvest_bt.cli.main import main

sys.exit(main())
