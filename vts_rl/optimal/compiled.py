"""The period map compiled to C (opt-in: VTS_RL_OPTIMAL_COMPILE=1, needs gcc).

IPOPT spends a third to a half of each iteration evaluating the constraint Jacobian and the
Hessian of the Lagrangian. CasADi evaluates an expanded expression graph in its own virtual
machine; compiled with gcc (CasADi's `jit`), the period map's Hessian evaluates about 5x faster.
What that buys depends on the size, measured here (one core): on a 10 s episode problem (1000
periods, RMS bound) IPOPT's time drops by about 1.2x and building the problem from 135 to 85 s,
but gcc first spends about 90 s on the derivatives, once per process; on short horizons the
interpreter is faster. Hence opt-in, for long solve campaigns (`vts-rl optimal`).
`benchmarks/bench_optimal.py --compare-compiled` measures the ratio.

The problem is the same function either way (tests/test_optimal_compiled.py: values, Jacobian and
Hessian agree to 1e-12); compiled and interpreted solves differ in the last bits of their
iterates, and every solution is checked by replaying it in the env. The generated sources and
libraries live in one temporary folder per process, removed at exit.
"""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import tempfile
from typing import Any

import casadi as ca

COMPILE_ENV = "VTS_RL_OPTIMAL_COMPILE"
COMPILER = "gcc"  # CasADi's shell compiler calls gcc
FLAGS = ["-O2"]

def available() -> bool:
    """Whether gcc is on the PATH."""
    return shutil.which(COMPILER) is not None


def enabled() -> bool:
    """Whether period maps are compiled: VTS_RL_OPTIMAL_COMPILE=1 and gcc on the PATH."""
    return os.environ.get(COMPILE_ENV, "0") == "1" and available()


@functools.cache
def _folder() -> str:
    """This process's folder for generated sources and libraries."""
    folder = tempfile.mkdtemp(prefix="vts_rl_casadi_")
    atexit.register(shutil.rmtree, folder, True)
    return folder


def compiled(function: ca.Function) -> ca.Function:
    """`function` (an SX function) with itself and every derivative CasADi asks of it compiled to C."""
    # the folder is removed as a whole at exit (CasADi's own cleanup would come after it and warn)
    opts: dict[str, Any] = {"jit": True, "compiler": "shell", "jit_name": function.name(), "jit_cleanup": False,
                            "jit_options": {"flags": FLAGS, "directory": _folder() + os.sep, "verbose": False,
                                            "cleanup": False}}
    inputs = function.sx_in()
    options: dict[str, Any] = {**opts, "der_options": opts}
    return ca.Function(function.name(), inputs, function.call(inputs), function.name_in(), function.name_out(),
                       options)
