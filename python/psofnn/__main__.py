"""``python -m psofnn``: the ``psofnn`` command."""
import sys

from .cli import main

sys.exit(main())
