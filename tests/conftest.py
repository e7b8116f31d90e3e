"""Test-wide settings: one BLAS thread, as the CLI uses (the matrices are small); the
doublet-lattice influence matrices cached in ``.pytest_cache/wingviz-aic`` of the checkout
(not the user's cache folder), kept between runs, unless ``WINGVIZ_CACHE_DIR`` is set; and
Ctrl-C live: a test run started in the background (where the shell starts it with SIGINT
ignored, which every command it runs would inherit) still tests how commands take Ctrl-C."""
import os
import signal
from pathlib import Path

from solver.threads import limit_blas_threads

limit_blas_threads()
os.environ.setdefault("WINGVIZ_CACHE_DIR", str(Path(__file__).parents[1] / ".pytest_cache"
                                               / "wingviz-aic"))
signal.signal(signal.SIGINT, signal.default_int_handler)
