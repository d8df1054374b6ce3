"""The threads a training computes on: torch's and the BLAS libraries' (numpy's and scipy's OpenBLAS,
or MKL), set for a block and put back after it."""

from __future__ import annotations

import os
from contextlib import contextmanager

from threadpoolctl import threadpool_limits

#: what a BLAS library reads when it loads (OpenBLAS, MKL): set for the block, so that one loaded
#: inside it (scipy's, at the yardstick's first solve) starts on the block's count too
BLAS_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextmanager
def compute_threads(n: int):
    """torch's intra-op threads and every BLAS library's threads at `n` for the block, each put back
    after it (torch's count, the loaded libraries' counts through threadpoolctl, the variables
    BLAS_VARIABLES as they were). The network is tiny: OpenBLAS's default of a thread per core,
    spinning between small products, cost a one-process 8-seed run about a quarter more CPU in the
    same wall time (docs/benchmarks.md, "A training's threads"). Limiting only the libraries loaded
    when the block starts was not enough: the CPU stayed where it had been.

    A BLAS library first loaded inside the block keeps the block's count after it (threadpoolctl
    puts back only the libraries it saw at the start), and OpenBLAS caps the variable at the core
    count. The counts are the process's: trainings in several threads of one process should share
    one block around all of them, not nest one each (the last to leave would put back another's)."""
    import torch

    torch_before = torch.get_num_threads()
    variables_before = {name: os.environ.get(name) for name in BLAS_VARIABLES}
    torch.set_num_threads(n)
    os.environ.update({name: str(n) for name in BLAS_VARIABLES})
    try:
        with threadpool_limits(limits=n, user_api="blas"):
            yield
    finally:
        torch.set_num_threads(torch_before)
        for name, value in variables_before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
