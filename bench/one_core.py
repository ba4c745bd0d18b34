"""Pin the benchmark to one core with single-threaded BLAS: import it before numpy.

Figures of the physics kernels are then the cost on one core, comparable between runs on a
machine whose other cores are busy.
"""
import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
