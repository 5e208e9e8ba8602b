"""The bundled station's entry point: `skyspec VERB ...`, as the installed console script."""
import multiprocessing
import sys

from skyspec.gcs.cli import main

if __name__ == "__main__":
    multiprocessing.freeze_support()   # worker processes (verify, regress) re-enter the frozen binary
    sys.exit(main())
