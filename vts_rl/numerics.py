"""Portable evaluation numerics: MKL's conditional numerical reproducibility (CNR) for agents' forward passes.

Why: torch's CPU wheels do their float32 GEMMs in MKL, which picks a kernel for the CPU it runs on;
kernels sum in different orders, so a policy's action differs in the 7th digit from one CPU to
another. The off-policy agents' closed loops amplify that: rerun on an AMD EPYC, their benchmark
episodes differed by up to 40 % from those of the machine that made the committed reports (PPO's by
4e-7, baselines' not at all). MKL's CNR mode "compatible" runs one code path on every x86 CPU
(Intel's documentation: the same results on Intel and compatible processors, with a fixed number of
threads; evaluation runs one torch thread). It must be chosen before MKL's first call in a process:
`MKL_CBWR=COMPATIBLE` in the environment does that, and `pin_blas_numerics` does it from Python
(MKL's `mkl_serv_cbwr_set`, exported by libtorch) when the process has not yet computed with torch.

Only evaluation pins (`agents.load_agent`): training keeps MKL's default, so a config trains the
bytes it trained before.
"""

from __future__ import annotations

import ctypes
import functools
import os
import warnings
from pathlib import Path

# mkl_cbwr.h
_MKL_CBWR_BRANCH = 1
_MKL_CBWR_COMPATIBLE = 3

PINNED = "mkl-cnr-compatible"  # MKL's compatible branch is in effect
NO_MKL = "no-mkl"  # this torch has no MKL to pin (e.g. a macOS or ARM build): numerics are its BLAS's
UNPINNED = "unpinned"  # MKL computed in this process before the pin: its default, CPU-dependent kernels


@functools.lru_cache(maxsize=None)
def _mkl() -> ctypes.CDLL | None:
    import torch

    library = Path(torch.__file__).parent / "lib" / "libtorch_cpu.so"
    try:
        lib = ctypes.CDLL(str(library))  # already loaded by `import torch`: the same handle
    except OSError:
        return None
    return lib if all(hasattr(lib, name) for name in ("mkl_serv_cbwr_get", "mkl_serv_cbwr_set")) else None


def blas_numerics() -> str:
    """Which numerics this process's torch GEMMs use: `PINNED`, `UNPINNED` or `NO_MKL`."""
    lib = _mkl()
    if lib is None:
        return NO_MKL
    return PINNED if lib.mkl_serv_cbwr_get(_MKL_CBWR_BRANCH) == _MKL_CBWR_COMPATIBLE else UNPINNED


@functools.lru_cache(maxsize=None)  # once per process: the mode cannot change after MKL's first call
def pin_blas_numerics() -> str:
    """Put MKL into its CNR compatible mode if it is not yet and still can be; returns `blas_numerics()`.

    Warns once when it is too late (torch computed in this process before, e.g. training): agents'
    episodes are then those of MKL's default kernels for this CPU, and off-policy agents' may differ
    from other processes' and machines' (set MKL_CBWR=COMPATIBLE in the environment to avoid that)."""
    lib = _mkl()
    if lib is not None and blas_numerics() == UNPINNED:
        lib.mkl_serv_cbwr_set(_MKL_CBWR_COMPATIBLE)  # fails (MODE_CHANGE_FAILURE) after MKL's first call
    state = blas_numerics()
    if state == UNPINNED:
        warnings.warn("torch computed in this process before the first agent was loaded, so MKL keeps its "
                      "CPU-dependent kernels: off-policy agents' episodes may differ on other machines "
                      f"(MKL_CBWR={os.environ.get('MKL_CBWR', '')!r}; set MKL_CBWR=COMPATIBLE to pin them)",
                      RuntimeWarning, stacklevel=2)
    return state
