"""The wheel carries what the main job needs: installed in a fresh virtual environment, it runs a
suite with a shipped agent from a folder that is not the repository."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(cmd, **kwargs):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{cmd}\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}"
    return done.stdout


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git to list the tracked files")
def test_wheel_installs_in_a_fresh_venv_and_runs_the_quick_suite_anywhere(tmp_path):
    # build from the tracked files only (what a clean checkout has)
    src = tmp_path / "src"
    _run(["git", "-C", ROOT, "worktree", "list"])  # a git checkout
    files = _run(["git", "-C", ROOT, "ls-files"]).split()
    for name in files:
        if (ROOT / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation", "-w", wheels, src])
    wheel = next(wheels.glob("vts_rl-*.whl"))
    # PyPI refuses a file over warehouse.constants.MAX_FILESIZE (100 * 1024 * 1024 bytes) without a granted
    # exception: whatever ships (agents, solutions, MPC episodes) has to fit under it
    assert wheel.stat().st_size <= 100 * 1024 * 1024, f"the wheel is {wheel.stat().st_size:,} bytes, over PyPI's limit"
    names = zipfile.ZipFile(wheel).namelist()
    for needed in ("vts_rl/data/shipped/configs/benchmark_suite.yaml", "vts_rl/data/shipped/configs/ppo_vts.yaml",
                   "vts_rl/data/shipped/agents/ppo_stiffness/final_model.zip",
                   "vts_rl/data/shipped/agents/ppo_stiffness/vecnormalize.pkl"):
        assert needed in names
    assert sum(n.startswith("vts_rl/data/optimal/") and n.endswith(".npz") for n in names) >= 8
    assert sum(n.startswith("vts_rl/data/mpc/") and n.endswith(".npz") for n in names) >= 8
    assert not any("__pycache__" in n for n in names)

    # a fresh venv that sees this machine's installed dependencies (no network, no torch download), with
    # no pip of its own (this pip installs into it: seconds less, and no old setuptools of the venv's to
    # shadow the one torch's metadata asks for); pip still checks that every dependency is there
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages", venv])
    py = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", py, "install", "--quiet", "--no-index", wheel])
    away = tmp_path / "elsewhere"
    away.mkdir()
    where = _run([py, "-c", "import vts_rl, vts_rl.shipped as s; print(vts_rl.__file__); print(s.shipped_root())"],
                 cwd=away).split()
    assert where[0].startswith(str(venv)) and where[1].startswith(str(venv)), where
    _run([venv / "bin" / "vts-rl", "benchmark", "--suite", "configs/benchmark_nominal.yaml", "--agents",
          "agents/ppo_stiffness", "--out", "report", "--quiet"], cwd=away)
    from vts_rl.benchmark.report import read_episodes

    rows = read_episodes(away / "report")
    assert {r["method"] for r in rows} == {"antiresonance", "second_mode", "oracle", "ppo_stiffness"}
    assert len(rows) == 40 and (away / "report" / "report.md").is_file()
