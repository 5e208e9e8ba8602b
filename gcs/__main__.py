import sys

from skyspec.gcs.cli import main

sys.exit(main())
