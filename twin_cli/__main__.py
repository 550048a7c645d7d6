"""python -m twin_cli: the twin command."""

import sys

from twin_cli.main import main

sys.exit(main())
