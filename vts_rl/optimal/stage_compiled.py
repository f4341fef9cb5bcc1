"""The stage functions of `stage_problem`, mapped over N periods, as C compiled once per machine.

Interpreted by CasADi, evaluating the derivatives of a 10 s episode (1000 periods) takes about
133 ms and converting its sparse outputs to numpy 50 ms more, which was 65 % of a `stage_ipm`
iteration (measured). CasADi's code generator writes the same functions as C (outputs densified);
gcc -O1 builds them in about 6 s and they evaluate in about 25 ms, called through ctypes on the
numpy arrays themselves (no copies). The values agree with the interpreter's to the bit on the
measured case (tests/test_stage_ipm.py compares them).

The shared library is cached in $VTS_RL_CASADI_CACHE (default ~/.cache/vts_rl/casadi), named by
the SHA-256 of its source, the compiler flags and the CasADi version, and written atomically, so it
is built once per machine and shape, not once per process. No gcc, or VTS_RL_STAGE_COMPILE=0: the
interpreter (`stage_problem`'s fallback).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from .stage_problem import NX, NZ, stage_functions

CACHE_ENV = "VTS_RL_CASADI_CACHE"
SWITCH_ENV = "VTS_RL_STAGE_COMPILE"
COMPILER = "gcc"
FLAGS = ("-O1", "-shared", "-fPIC")  # -O2 took 8.4 s instead of 5.8 s and ran no faster (measured)


def cache_dir() -> Path:
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "vts_rl" / "casadi"


def enabled() -> bool:
    return os.environ.get(SWITCH_ENV, "1") != "0" and shutil.which(COMPILER) is not None


def _dense(function: ca.Function, transposed: tuple[int, ...] = ()) -> ca.Function:
    """The function with dense outputs; those numbered in `transposed` transposed, so that CasADi's
    column-major layout of a (rows, cols) output is numpy's row-major (rows, cols) (no copy later)."""
    inputs = function.sx_in()
    outputs = [ca.densify(o.T if i in transposed else o) for i, o in enumerate(function.call(inputs))]
    return ca.Function(function.name() + "_dense", inputs, outputs)


def build_library(source: str, name: str) -> Path:
    """The shared library of a generated C source, built once per machine (cached by SHA-256)."""
    version = str(getattr(ca, "__version__", ""))
    digest = hashlib.sha256("\n".join([source, " ".join(FLAGS), version]).encode()).hexdigest()[:24]
    target = cache_dir() / f"{name}_{digest}.so"
    if target.is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        c_file = Path(tmp) / f"{name}.c"
        c_file.write_text(source)
        built = Path(tmp) / "lib.so"
        subprocess.run([COMPILER, *FLAGS, "-o", str(built), str(c_file)], check=True, capture_output=True)
        os.replace(built, target)  # atomic: a concurrent builder writes the same bytes
    return target


class _CFunction:
    """A generated CasADi function in a shared library, called on numpy buffers."""

    def __init__(self, lib: ctypes.CDLL, name: str, n_in: int, n_out: int) -> None:
        self._f = getattr(lib, name)
        self._f.restype = ctypes.c_int
        work = getattr(lib, name + "_work")
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work(*[ctypes.byref(s) for s in sizes])
        sz_arg, sz_res, sz_iw, sz_w = (int(s.value) for s in sizes)
        self._arg = (ctypes.c_void_p * max(sz_arg, n_in))()
        self._res = (ctypes.c_void_p * max(sz_res, n_out))()
        self._iw = np.zeros(max(sz_iw, 1), dtype=np.int64)
        self._w = np.zeros(max(sz_w, 1), dtype=np.float64)

    def __call__(self, inputs: list[np.ndarray], outputs: list[np.ndarray]) -> None:
        for i, a in enumerate(inputs):
            self._arg[i] = a.ctypes.data
        for i, r in enumerate(outputs):
            self._res[i] = r.ctypes.data
        status = self._f(self._arg, self._res, self._iw.ctypes.data_as(ctypes.c_void_p),
                         self._w.ctypes.data_as(ctypes.c_void_p), 0)
        if status != 0:
            raise RuntimeError(f"stage_compiled: the generated function returned {status}")


def compile_mapped(functions: dict[str, tuple[ca.Function, tuple[int, ...]]], n: int, library: str
                   ) -> dict[str, _CFunction]:
    """{name: callable}: each function dense (its outputs numbered in the tuple transposed, `_dense`),
    mapped serially over n periods, generated into one C library `library` and loaded."""
    gen = ca.CodeGenerator(library, {"with_header": False})
    mapped = {}
    for name, (function, transposed) in functions.items():
        mapped[name] = _dense(function, transposed=transposed).map(n, "serial")
        inputs = mapped[name].mx_in()
        gen.add(ca.Function(name, inputs, mapped[name].call(inputs)))
    lib = ctypes.CDLL(str(build_library(gen.dump(), library)))
    return {name: _CFunction(lib, name, f.n_in(), f.n_out()) for name, f in mapped.items()}


class CompiledStages:
    """values(z, ...) and derivatives(z, ..., lam, y) over n periods, inputs and outputs in numpy layout:
    per-period rows (n, ...), i.e. CasADi's column-major (..., n) without a copy."""

    def __init__(self, n_sub: int, dt_sub_s: float, n: int) -> None:
        values, derivs = stage_functions(n_sub, dt_sub_s)
        self.n, self.n_sub = n, n_sub
        self.n_terms = values.size1_out(1)
        vname, dname = f"vts_values_{n}", f"vts_derivatives_{n}"
        built = compile_mapped({vname: (values, ()), dname: (derivs, (2, 3, 4))},  # the Jacobians and the Hessian
                               n, f"vts_stage_{n_sub}_{n}")
        self._values, self._derivs = built[vname], built[dname]

    def _inputs(self, zs: np.ndarray, model: np.ndarray, pattern: np.ndarray, uniform: float, q_d: np.ndarray,
                inv_nb2: float) -> list[np.ndarray]:
        n = self.n
        return [np.ascontiguousarray(zs[:-1], dtype=np.float64),
                np.ascontiguousarray(np.broadcast_to(model, (n, len(model))), dtype=np.float64),
                np.ascontiguousarray(pattern.T, dtype=np.float64), np.full(n, uniform, dtype=np.float64),
                np.ascontiguousarray(q_d, dtype=np.float64), np.full(n, inv_nb2, dtype=np.float64)]

    def values(self, zs: np.ndarray, model: np.ndarray, pattern: np.ndarray, uniform: float, q_d: np.ndarray,
               inv_nb2: float) -> tuple[np.ndarray, np.ndarray]:
        f = np.empty((self.n, NX))
        t = np.empty((self.n, self.n_terms))
        self._values(self._inputs(zs, model, pattern, uniform, q_d, inv_nb2), [f, t])
        return f, t

    def derivatives(self, zs: np.ndarray, model: np.ndarray, pattern: np.ndarray, uniform: float, q_d: np.ndarray,
                    inv_nb2: float, lam: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        """(F~ (n, NX), T~ (n, nt), dF~/dz (n, NX, NZ), dT~/dz (n, nt, NZ), Hessian (n, NZ, NZ))."""
        n, nt = self.n, self.n_terms
        outs = [np.empty((n, NX)), np.empty((n, nt)), np.empty((n, NX, NZ)), np.empty((n, nt, NZ)),
                np.empty((n, NZ, NZ))]
        ins = self._inputs(zs, model, pattern, uniform, q_d, inv_nb2)
        ins += [np.ascontiguousarray(lam, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64)]
        self._derivs(ins, outs)
        return tuple(outs)


@functools.lru_cache(maxsize=None)
def compiled_stages(n_sub: int, dt_sub_s: float, n: int) -> CompiledStages | None:
    """The compiled stage functions for n periods, or None where compiling is off or impossible."""
    if not enabled():
        return None
    try:
        return CompiledStages(n_sub, dt_sub_s, n)
    except (OSError, subprocess.CalledProcessError):
        return None
