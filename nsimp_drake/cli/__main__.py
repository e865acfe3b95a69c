"""`python -m nsimp_drake.cli`: the `nsimp-drake` command line."""

import sys

from nsimp_drake.cli.main import main

sys.exit(main())
