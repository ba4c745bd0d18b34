"""rclpy nodes of soilcomp_ros: thin wiring of topics, parameters, time and diagnostics."""
import os

# The physics kernels are small matrix-vector products: on a tractor computer's few cores one
# BLAS thread per node is faster than a pool fighting the other nodes. Set before numpy loads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
