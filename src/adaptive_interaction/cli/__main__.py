"""``python -m adaptive_interaction.cli``: the same as the ``adaptive-interaction`` command."""

import sys

from .main import main

sys.exit(main())
