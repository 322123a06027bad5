import os

# keep numerics single-threaded and deterministic in the test-suite
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "2")
