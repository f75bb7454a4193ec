import os

os.environ.setdefault("RERUN_ANALYTICS", "0")
if "PYTEST_XDIST_WORKER" in os.environ:
    # `make test` runs one worker per core; a worker's torch keeps to its own core.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
