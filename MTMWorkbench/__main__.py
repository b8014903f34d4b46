import sys

from MTMWorkbench.cli import main

sys.exit(main())
