"""``python -m sklearn_gvgplace``: the ``gvgplace`` command line."""

import sys

from ._cli import main

sys.exit(main())
