import sys

from gyroqual.cli import main

sys.exit(main())
