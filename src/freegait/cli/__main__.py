"""``python -m freegait.cli``: the ``freegait`` command."""

import sys

from freegait.cli import main

sys.exit(main())
