"""Provenance: training commands are written relative to the project, and each shipped agent's command
reruns to the config it shipped with."""

import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from vts_rl.training.runner import portable_command

ROOT = Path(__file__).resolve().parents[1]


def test_commands_are_written_relative_to_the_project():
    argv = ["/opt/py/bin/vts-rl", "train", str(ROOT / "configs" / "ppo_vts.yaml"), "--out", str(ROOT / "runs" / "x"),
            "model_kwargs.n_epochs=3", "--seed", "1"]
    assert portable_command(argv) == "vts-rl train configs/ppo_vts.yaml --out runs/x model_kwargs.n_epochs=3 --seed 1"


TINY_RUN = {"ppo": {"n_steps": 32, "batch_size": 64}, "off_policy": {"learning_starts": 32, "batch_size": 32}}


@pytest.mark.parametrize("agent", ["ppo_stiffness", "ppo_vts", "ppo_residual", "ppo_robust", "sac_stiffness",
                                   "td3_stiffness", "tqc_stiffness"])
def test_shipped_agent_commands_rerun(agent, tmp_path):
    """Each shipped agent's command.txt, run from the project root with a tiny budget, trains the
    same config (the agent's own config.yaml, budget and output folder aside)."""
    words = shlex.split((ROOT / "agents" / agent / "command.txt").read_text())
    assert words[:2] == ["vts-rl", "train"] and not any(w.startswith("/") for w in words)
    out = tmp_path / "run"
    words[words.index("--out") + 1] = str(out)
    shipped = yaml.safe_load((ROOT / "agents" / agent / "config.yaml").read_text())
    small = TINY_RUN["ppo" if shipped["algo"] == "ppo" else "off_policy"]
    tiny = ["n_envs=2", "eval.freq=10000"] + [f"model_kwargs.{k}={v}" for k, v in small.items()]
    words[3:3] = tiny  # overrides right after the config, as the CLI reads them
    done = subprocess.run([sys.executable, "-m", "vts_rl.cli", *words[1:], "--timesteps", "64"], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    trained = yaml.safe_load((out / "config.yaml").read_text())
    for key in ("n_envs", "total_timesteps", "eval"):
        trained.pop(key), shipped.pop(key)
    for key in small:
        trained["model_kwargs"].pop(key), shipped["model_kwargs"].pop(key)
    assert trained == shipped
    assert (out / "final_model.zip").is_file()


def _distilled_agents() -> list[Path]:
    return sorted(p.parent for p in (ROOT / "agents").rglob("distill.yaml"))


def test_shipped_distilled_agents_record_the_config_and_command_that_made_them():
    """Each shipped `vts-rl distill` agent: its command names a shipped distillation config, and its
    distill.yaml and config.yaml are that config (with the command's --seed) and its student, resolved now."""
    from vts_rl.distill import load_distill_config
    from vts_rl.distill.config import public_record

    folders = _distilled_agents()
    assert folders, "no shipped distilled agent"
    for folder in folders:
        words = shlex.split((folder / "command.txt").read_text())
        assert words[:2] == ["vts-rl", "distill"] and not any(w.startswith("/") for w in words), folder
        config = load_distill_config(ROOT / words[2])
        if "--seed" in words:
            config["seed"] = int(words[words.index("--seed") + 1])
        meta = json.loads((folder / "meta.json").read_text())
        assert meta["seed"] == config["seed"], folder

        def plain(value):
            return yaml.safe_load(yaml.safe_dump(value, sort_keys=False))

        assert yaml.safe_load((folder / "distill.yaml").read_text()) == plain(public_record(config)), folder
        assert yaml.safe_load((folder / "config.yaml").read_text()) == plain(config["student_config"]), folder
