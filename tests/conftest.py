import os

# one BLAS thread: the tests run dense LAPACK on small matrices, where threads only add overhead
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
