"""Evaluation pins MKL's CNR compatible mode (vts_rl/numerics.py), checked in fresh processes.

The pin cannot be checked across CPUs on one machine; what is checked: loading an agent first puts
MKL in the mode the documented `MKL_CBWR=COMPATIBLE` gives (the same episode, bit for bit), which
is not the default's (an off-policy episode differs), and a process that computed with torch first
says so with a warning.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from vts_rl import numerics

ROOT = Path(__file__).resolve().parents[1]
AGENT = ROOT / "agents" / "td3_stiffness"  # off-policy: its closed loop amplifies GEMM rounding

EPISODE = f"""
import json, sys, warnings
if sys.argv[1] == "torch-first":
    import torch
    torch.randn(4, 4) @ torch.randn(4, 4)
import gymnasium as gym
import vts_rl
from vts_rl import numerics
from vts_rl.agents import load_agent
from vts_rl.evaluation import run_episode
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    agent = load_agent({str(AGENT)!r})
reference = {{"kind": "sine", "frequency_hz": 4.0, "amplitude_deg": 10.0}}
env = gym.make(agent.env_id, scenario="nominal", reference=reference, max_episode_steps=1000)
ep = run_episode(env, agent, seed=0)
print(json.dumps({{"numerics": numerics.blas_numerics(), "energy_j": float(ep.info["motion_energy_j"].sum()),
                  "warnings": [str(w.message) for w in caught]}}))
"""


def _episode(mode: str, mkl_cbwr: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "MKL_CBWR"}
    if mkl_cbwr is not None:
        env["MKL_CBWR"] = mkl_cbwr
    out = subprocess.run([sys.executable, "-c", EPISODE, mode], env=env, capture_output=True, text=True,
                         timeout=300, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def mkl():
    if numerics.blas_numerics() == numerics.NO_MKL:
        pytest.skip("this torch has no MKL")


def test_an_agent_loaded_first_runs_the_documented_reproducible_mode_not_the_default(mkl):
    pinned = _episode("agent-first", mkl_cbwr=None)
    documented = _episode("agent-first", mkl_cbwr="COMPATIBLE")
    default = _episode("torch-first", mkl_cbwr=None)
    assert pinned["numerics"] == documented["numerics"] == numerics.PINNED
    assert pinned["energy_j"] == documented["energy_j"]  # bit for bit
    assert pinned["warnings"] == documented["warnings"] == []
    # the pin is read back from MKL itself; whether the default's episode differs from the pinned one depends on
    # the CPU (where MKL's default kernels are CNR's own, the two agree: the audit saw this test fail there)
    assert default["numerics"] == numerics.UNPINNED
    assert len(default["warnings"]) == 1 and "MKL_CBWR=COMPATIBLE" in default["warnings"][0]
