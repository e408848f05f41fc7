"""The lattice tire body and tread columns: layout (numpy) and kernels (numba)."""
