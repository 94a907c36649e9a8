"""``python -m leggedhybrid`` is the ``leggedhybrid`` command."""
import sys

from .cli import main

sys.exit(main())
