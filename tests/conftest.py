import os

# Small matrices on a shared 2-core machine: threaded BLAS only adds
# contention (must be set before numpy is first imported).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

# the tests' shared helpers (models.py, sweep_funcs.py) live beside this
# file; the tests in the subfolders import them by name
import sys  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
