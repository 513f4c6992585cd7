"""``python -m rapidgen``: the same command line as the ``rapidgen`` script."""

import sys

from rapidgen.cli.main import main

sys.exit(main())
