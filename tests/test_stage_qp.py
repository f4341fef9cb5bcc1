"""The stage-structured L1 QP interior point (`vts_rl.optimal.stage_qp`) against IPOPT on the same QP."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from vts_rl.optimal.stage_qp import NotConvex, StageQP, solve


def _random_qp(seed: int, n: int = 25, nx: int = 6, nu: int = 2, nt: int = 8, fixed=(0, 1, 5)) -> StageQP:
    rng = np.random.default_rng(seed)
    nz = nx + nu
    A = np.eye(nx) + 0.1 * rng.standard_normal((n, nx, nx))
    B = 0.3 * rng.standard_normal((n, nx, nu))
    b = 0.1 * rng.standard_normal((n, nx))
    G = rng.standard_normal((n, nt, nz))
    t = rng.standard_normal((n, nt))
    M = 0.3 * rng.standard_normal((n + 1, nz, nz))
    H = 0.1 * np.einsum("kij,klj->kil", M, M)
    H[-1, nx:, :] = 0.0
    H[-1, :, nx:] = 0.0
    h = 0.1 * rng.standard_normal((n + 1, nz))
    h[-1, nx:] = 0.0
    lo, hi = -2.0 * np.ones((n + 1, nz)), 2.0 * np.ones((n + 1, nz))
    lo[:, 5], hi[:, 5] = -np.inf, np.inf  # an unbounded state, like the RMS accumulator
    fixed0 = np.zeros(nx, dtype=bool)
    fixed0[list(fixed)] = True
    return StageQP(H=H, h=h, A=A, B=B, b=b, G=G, t=t, lo=lo, hi=hi, fixed0=fixed0)


def _ipopt(qp: StageQP) -> tuple[float, np.ndarray]:
    """The same QP with each |.| split into p - m, p, m >= 0, solved by IPOPT."""
    n, nt, nz = qp.G.shape
    nx = qp.nx
    opti = ca.Opti()
    d = [opti.variable(nz) for _ in range(n)] + [opti.variable(nx)]
    f = 0
    for k in range(n):
        p, m = opti.variable(nt), opti.variable(nt)
        f += 0.5 * ca.mtimes([d[k].T, qp.H[k], d[k]]) + ca.dot(qp.h[k], d[k]) + ca.sum1(p + m)
        opti.subject_to(qp.t[k] + qp.G[k] @ d[k] == p - m)
        opti.subject_to(p >= 0)
        opti.subject_to(m >= 0)
        opti.subject_to(d[k + 1][:nx] == qp.A[k] @ d[k][:nx] + qp.B[k] @ d[k][nx:] + qp.b[k])
    f += 0.5 * ca.mtimes([d[n].T, qp.H[n][:nx, :nx], d[n]]) + ca.dot(qp.h[n][:nx], d[n])
    for k in range(n + 1):
        for i in range(nz if k < n else nx):
            if np.isfinite(qp.lo[k, i]) and not (k == 0 and i < nx and qp.fixed0[i]):
                opti.subject_to(opti.bounded(qp.lo[k, i], d[k][i], qp.hi[k, i]))
    for i in np.flatnonzero(qp.fixed0):
        opti.subject_to(d[0][i] == 0)
    opti.minimize(f)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-10})
    sol = opti.solve()
    return float(sol.value(f)), np.array([sol.value(d[k]) for k in range(n)])


@pytest.mark.parametrize("seed,fixed", [(0, (0, 1, 5)), (1, (0, 1, 2, 3, 4, 5)), (2, ())])
def test_matches_ipopt(seed, fixed):
    qp = _random_qp(seed, fixed=fixed)
    res = solve(qp)
    assert res.converged
    f_ref, d_ref = _ipopt(qp)
    assert res.objective == pytest.approx(f_ref, rel=1e-6)
    assert np.max(np.abs(res.d[:-1] - d_ref)) < 1e-3
    # the step meets the dynamics, the bounds and the fixed start
    nx = qp.nx
    dyn = (np.einsum("kij,kj->ki", qp.A, res.d[:-1, :nx]) + np.einsum("kij,kj->ki", qp.B, res.d[:-1, nx:]) + qp.b
           - res.d[1:, :nx])
    assert np.max(np.abs(dyn)) < 1e-8
    assert np.all(res.d[:-1] >= qp.lo[:-1] - 1e-9) and np.all(res.d[:-1] <= qp.hi[:-1] + 1e-9)
    assert np.all(res.d[0, :nx][qp.fixed0] == 0.0)
    assert np.all(np.abs(res.y) <= 1.0 + 1e-9)


def test_same_bytes_twice():
    qp = _random_qp(3)
    a, b = solve(qp), solve(qp)
    assert a.d.tobytes() == b.d.tobytes() and a.iterations == b.iterations


def test_not_convex_is_reported():
    qp = _random_qp(4)
    qp.H[:-1, 6, 6] = -1e3  # strongly negative curvature in an input: no unique minimizer
    with pytest.raises(NotConvex):
        solve(qp)
