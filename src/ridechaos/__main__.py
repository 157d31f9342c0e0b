"""``python -m ridechaos``: the command line."""

import sys

from ridechaos.cli import main

sys.exit(main())
