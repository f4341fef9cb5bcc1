"""The period map compiled to C is the same function as the interpreted one (values and the derivatives IPOPT uses).

That the same function gives the same optimum is then IPOPT's business; a 10 s solve both ways is
`benchmarks/bench_optimal.py --compare-compiled --horizon 10`.
"""

import casadi as ca
import numpy as np
import pytest

from vts_rl.optimal import compiled
from vts_rl.optimal.episode_env import make_env
from vts_rl.optimal.model import N_MODEL, model_vector, period_function

needs_gcc = pytest.mark.skipif(not compiled.available(), reason="no gcc on the PATH")
# The env has 10 substeps; the builder is the same for any number, and 3 compile in 13 s instead of 52 s.
N_SUB, DT_SUB_S = 3, 1e-3
MULTISINE = {"kind": "multisine", "amplitudes_deg": [7.0, 3.0], "frequencies_hz": [1.5, 2.7], "phases_rad": [0.0, 0.0]}


def _model():
    from vts_rl.baselines import find_batch

    env = make_env(MULTISINE, 1.0, 100.0, {"scenario": "friction"}, None)
    env.reset(seed=0)
    batch = find_batch(env)
    model = model_vector(batch.plants[0], batch.mechs[0])
    env.close()
    return model


def test_compiling_is_opt_in(monkeypatch):
    monkeypatch.delenv(compiled.COMPILE_ENV, raising=False)
    assert not compiled.enabled()
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    assert compiled.enabled() == compiled.available()


@needs_gcc
def test_compiled_period_map_equals_the_interpreted_one_with_its_derivatives():
    interpreted = period_function(N_SUB, DT_SUB_S)
    fast = compiled.compiled(interpreted)
    model = _model()  # with friction: the tanh term is live
    assert len(model) == N_MODEL
    rng = np.random.default_rng(0)
    inputs = [ca.MX.sym(n, interpreted.size_in(i)) for i, n in enumerate(interpreted.name_in())]
    flat = ca.vertcat(inputs[0], inputs[1], inputs[2], inputs[3])  # state, x, tau, dx: the decision variables
    n_out = sum(interpreted.numel_out(i) for i in range(interpreted.n_out()))
    weights = ca.DM(rng.standard_normal(n_out))  # Lagrange multipliers, the same for both
    jac = {}
    for name, fn in (("interpreted", interpreted), ("compiled", fast)):
        out = ca.vertcat(*fn.call(inputs))
        # value, constraint Jacobian and Hessian of a Lagrangian: what IPOPT asks for
        jac[name] = ca.Function(name, inputs, [out, ca.jacobian(out, flat), ca.hessian(ca.dot(weights, out), flat)[0]])
    for _ in range(5):
        args = [np.array([0.1, 2.0, 0.08, 1.5]) * rng.uniform(-1, 1, 4), 0.03 + 0.05 * rng.uniform(),
                120.0 * rng.uniform(-1, 1), 0.001 * rng.uniform(-1, 1), model,
                np.where(rng.uniform(size=N_SUB) < 0.3, np.sign(rng.uniform(-1, 1)), 0.0), float(rng.uniform() < 0.5)]
        slow_out = [np.array(v) for v in jac["interpreted"](*args)]
        fast_out = [np.array(v) for v in jac["compiled"](*args)]
        for a, b in zip(slow_out, fast_out):
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * max(1.0, float(np.abs(a).max())))
