import sys

from kinegraph.cli.main import main

sys.exit(main())
