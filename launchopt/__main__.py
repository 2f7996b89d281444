"""``python -m launchopt`` is the ``launchopt`` command."""

from .cli import run

run()
