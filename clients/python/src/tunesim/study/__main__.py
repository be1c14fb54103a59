"""python -m tunesim.study: the same as tunesim-study (the guard matters: Dask's worker
processes import the main module)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
