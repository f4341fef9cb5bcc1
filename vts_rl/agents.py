"""Trained SB3 agents as policies for the shared evaluation loop.

`load_agent(path)` takes a run directory, an agent directory (as shipped in
`agents/`) or a model `.zip`. Beside the model it looks for
`vecnormalize.pkl` (observation normalization statistics) and `config.yaml`
(algorithm and env id). The returned object has SB3's `predict` and
normalizes observations exactly as during training.
"""

from __future__ import annotations

import pickle
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .training.config import ALGO_MODULES, ALGOS, algo_class


@dataclass
class AgentPolicy:
    """An SB3 model plus its observation normalization."""

    name: str
    model: object
    obs_rms: object = None
    clip_obs: float = 10.0
    epsilon: float = 1e-8
    env_id: str | None = None
    algo: str | None = None
    path: str | None = None

    def normalize(self, obs):
        if self.obs_rms is None:
            return obs
        o = (np.asarray(obs, dtype=np.float64) - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon)
        return np.clip(o, -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.model.predict(self.normalize(observation), state=state, episode_start=episode_start,
                                  deterministic=deterministic)


def _model_file(path: Path) -> Path:
    if path.is_file():
        return path
    for name in ("final_model.zip", "best_model.zip", "model.zip"):
        if (path / name).is_file():
            return path / name
    raise FileNotFoundError(f"{path}: no model file (final_model.zip, best_model.zip or model.zip)")


def load_agent(path, name=None, algo=None) -> AgentPolicy:
    """Load an agent; errors are one line naming the file."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such agent, run directory or model file")
    model_file = _model_file(path)
    folder = model_file.parent
    config: dict = {}
    if (folder / "config.yaml").is_file():
        config = yaml.safe_load((folder / "config.yaml").read_text()) or {}
    algo = algo or config.get("algo")
    if algo is None:
        algo = _algo_from_zip(model_file)
    if algo not in ALGOS:
        raise ValueError(f"{model_file}: unknown algorithm {algo!r}; pass one of {', '.join(ALGOS)}")
    if not zipfile.is_zipfile(model_file):
        raise ValueError(f"{model_file}: not an SB3 model file (not a zip archive)")
    try:
        model = algo_class(algo).load(model_file, device="cpu")
    except Exception as exc:  # SB3 raises many kinds on a corrupt file: report one line
        raise ValueError(f"{model_file}: cannot load as {algo.upper()} model ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''})") from None
    obs_rms, clip = None, 10.0
    norm_file = folder / "vecnormalize.pkl"
    if norm_file.is_file():
        try:
            with open(norm_file, "rb") as fh:
                vn = pickle.load(fh)
        except Exception as exc:
            raise ValueError(f"{norm_file}: unreadable normalization statistics ({type(exc).__name__})") from None
        if getattr(vn, "norm_obs", True):
            obs_rms, clip = vn.obs_rms, float(vn.clip_obs)
    if name is None:  # runs of `--seeds`: name them group/seed_N so that seeds of two groups differ
        name = f"{folder.parent.name}/{folder.name}" if re.fullmatch(r"seed_?\d+", folder.name) else folder.name
    return AgentPolicy(name, model, obs_rms, clip, env_id=config.get("env_id"), algo=algo,
                       path=str(model_file))


def _algo_from_zip(model_file: Path) -> str | None:
    try:
        with zipfile.ZipFile(model_file) as z:
            data = z.read("data").decode("utf-8", "replace")
    except (zipfile.BadZipFile, KeyError, OSError):
        raise ValueError(f"{model_file}: not an SB3 model file") from None
    for algo in ALGOS:
        if f"{ALGO_MODULES[algo]}." in data:
            return algo
    return None
