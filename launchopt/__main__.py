"""``python -m launchopt`` is the ``launchopt`` command."""

import sys

from .cli import main

sys.exit(main())
