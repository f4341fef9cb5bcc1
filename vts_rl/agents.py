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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .algos import ALGO_MODULES, ALGOS, algo_class
from .errors import UserError
from .numerics import pin_blas_numerics
from .typing_aliases import PathLike
from .yaml_files import read_yaml


def normalize_observation(obs: np.ndarray, obs_rms: Any, clip_obs: float, epsilon: float) -> np.ndarray:
    """VecNormalize's observation transform with fixed statistics: clip((obs - mean) / sqrt(var + eps)), float32."""
    o = (np.asarray(obs, dtype=np.float64) - obs_rms.mean) / np.sqrt(obs_rms.var + epsilon)
    return np.clip(o, -clip_obs, clip_obs).astype(np.float32)


@dataclass
class AgentPolicy:
    """An SB3 model plus its observation normalization."""

    name: str
    model: Any            # the SB3 model
    obs_rms: Any = None   # its VecNormalize observation statistics (RunningMeanStd), if any
    clip_obs: float = 10.0
    epsilon: float = 1e-8
    env_id: str | None = None
    algo: str | None = None
    path: str | None = None
    normalization: str = "none"  # the statistics file used, or "none"
    export_difference: float | None = None  # largest |compiled actor - predict| seen by `batch_policy`
    _batch_policy: Any = field(default=None, repr=False)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return obs
        return normalize_observation(obs, self.obs_rms, self.clip_obs, self.epsilon)

    def batch_policy(self) -> Any:
        """The policy batched evaluation runs: the compiled actor (`compiled_actor.ExportedActor`, whose
        action for a row does not depend on the other rows or on the CPU's BLAS), checked against this
        agent's `predict` on first use; an actor it cannot export runs through `predict` itself."""
        if self._batch_policy is None:
            import warnings

            from .compiled_actor import NotExportable, check_against_predict, export_actor

            try:
                actor = export_actor(self)
                self.export_difference = check_against_predict(actor, self, _check_observations(self.model))
                self._batch_policy = actor
            except NotExportable as exc:
                warnings.warn(f"{self.name}: evaluated through SB3's predict ({exc}); its actions may depend "
                              "on the batch they are computed in", stacklevel=2)
                self._batch_policy = self
        return self._batch_policy

    def predict(self, observation: np.ndarray, state: tuple[np.ndarray, ...] | None = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        return self.model.predict(self.normalize(observation), state=state, episode_start=episode_start,
                                  deterministic=deterministic)


def _check_observations(model: Any, count: int = 64) -> np.ndarray:
    """Observations the export is checked on: zeros and seeded normal draws, scaled to the space."""
    shape = model.observation_space.shape
    rng = np.random.default_rng(0)
    draws = rng.standard_normal((count - 1, *shape)) * 2.0
    high = np.asarray(model.observation_space.high, dtype=np.float64)
    return np.clip(np.concatenate([np.zeros((1, *shape)), draws]), -high, high).astype(np.float32)


# the normalization statistics saved with each kind of model file (runner.py writes them)
STATS_FILES = {"final_model.zip": "vecnormalize.pkl", "best_model.zip": "best_vecnormalize.pkl",
               "model.zip": "vecnormalize.pkl"}


def _model_file(path: Path) -> Path:
    if path.is_file():
        return path
    for name in ("final_model.zip", "best_model.zip", "model.zip"):
        if (path / name).is_file():
            return path / name
    raise UserError(f"{path}: no model file (final_model.zip, best_model.zip or model.zip)")


def _run_config(model_file: Path) -> tuple[dict, Path | None]:
    """The training config of a model: config.yaml beside it, or the run's for a checkpoint's model."""
    folder = model_file.parent
    candidates = [folder / "config.yaml"]
    if folder.parent.name == "checkpoints":
        candidates.append(folder.parent.parent / "config.yaml")
    for cfg in candidates:
        if cfg.is_file():
            config = read_yaml(cfg, "config")
            if not isinstance(config, dict):
                raise UserError(f"{cfg}: a config must be a mapping of keys, got {config!r}")
            return config, cfg
    return {}, None


def _trained_with_obs_normalization(config: dict) -> bool | None:
    """True/False from the run's config; None when there is no config (a bare model file)."""
    if not config:
        return None
    norm = config.get("normalize", False)
    return norm is True or (isinstance(norm, dict) and norm.get("norm_obs", True))


def _load_stats(norm_file: Path):
    try:
        with open(norm_file, "rb") as fh:
            return pickle.load(fh)
    except Exception as exc:
        raise UserError(f"{norm_file}: unreadable normalization statistics ({type(exc).__name__})") from None


def load_agent(path: PathLike, name: str | None = None, algo: str | None = None,
               env_id: str | None = None) -> AgentPolicy:
    """Load an agent; errors are one line naming the file.

    :param path: a run directory, an agent directory or a model .zip
    :param name: the name in reports (default: the folder's name)
    :param algo: the algorithm of a bare .zip (default: from config.yaml or the zip's content)
    :param env_id: the env id of a bare .zip (required when no config.yaml says it)
    A model trained with observation normalization is never run without its statistics: they are
    loaded from the file saved with it (`STATS_FILES`) or loading fails. A bare .zip without a config
    uses a vecnormalize.pkl beside it if there is one, else runs on raw observations
    (`AgentPolicy.normalization` says which). MKL is first put into its reproducible mode
    (`numerics.pin_blas_numerics`), so that episodes do not depend on the CPU's GEMM kernels.
    """
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: no such agent, run directory or model file")
    model_file = _model_file(path)
    folder = model_file.parent
    config, config_file = _run_config(model_file)
    algo = algo or config.get("algo")
    if algo is None:
        algo = _algo_from_zip(model_file)
    if algo is None:
        raise UserError(f"{model_file}: no config.yaml beside it and the zip does not name a known algorithm; "
                        f"pass --algo ({', '.join(ALGOS)}) and --env-id")
    if algo not in ALGOS:
        raise UserError(f"{model_file}: unknown algorithm {algo!r}; pass one of {', '.join(ALGOS)} (--algo)")
    if not zipfile.is_zipfile(model_file):
        raise UserError(f"{model_file}: not an SB3 model file (not a zip archive)")
    env_id = env_id or config.get("env_id")
    if env_id is None:
        raise UserError(f"{model_file}: no config.yaml says which env it acts in; pass --env-id "
                        "(e.g. vts_rl/VTSStiffness-v0)")
    pin_blas_numerics()  # before the model's first torch op: portable episodes (vts_rl/numerics.py)
    try:
        model = algo_class(algo).load(model_file, device="cpu")
    except Exception as exc:  # SB3 raises many kinds on a corrupt file: report one line
        raise UserError(f"{model_file}: cannot load as {algo.upper()} model ({type(exc).__name__}: "
                        f"{str(exc).splitlines()[0] if str(exc) else ''})") from None
    norm_file = folder / STATS_FILES.get(model_file.name, "vecnormalize.pkl")
    needed = _trained_with_obs_normalization(config)
    obs_rms, clip, normalization = None, 10.0, "none"
    if norm_file.is_file() and needed is not False:
        vn = _load_stats(norm_file)
        if getattr(vn, "norm_obs", True):
            obs_rms, clip, normalization = vn.obs_rms, float(vn.clip_obs), norm_file.name
    elif needed:
        raise UserError(f"{model_file}: trained with observation normalization ({config_file}) but "
                        f"{norm_file.name} is missing beside it; it cannot be evaluated without its statistics")
    if name is None:  # runs of `--seeds`: name them group/seed_N so that seeds of two groups differ
        name = f"{folder.parent.name}/{folder.name}" if re.fullmatch(r"seed_?\d+", folder.name) else folder.name
    return AgentPolicy(name, model, obs_rms, clip, env_id=env_id, algo=algo, path=str(model_file),
                       normalization=normalization)


def teacher_label(spec: dict[str, Any]) -> str:
    """A distillation record's teacher as the leaderboard names it: the baseline, with the `MPCSettings`
    fields its `teacher_settings` changed, e.g. "mpc_h0.25 (torque_rate_weight_j_per_nm2=0.0001)" (two
    teachers of one name are two teachers)."""
    settings = spec.get("teacher_settings") or {}
    changed = ", ".join(f"{key}={value:g}" if isinstance(value, float) else f"{key}={value}"
                        for key, value in sorted(settings.items()))
    return f"{spec.get('teacher')} ({changed})" if changed else str(spec.get("teacher"))


def agent_lineage(folder: PathLike) -> tuple[str, str | None]:
    """How an agent learned, from its folder: ("imitation", teacher) for a `vts-rl distill` result (its
    distill.yaml), ("imitation + RL", teacher) for a run fine-tuned from one (`init_from` in its
    config.yaml), else ("RL", None). The leaderboard labels each agent group with it."""
    folder = Path(folder)
    distilled = folder / "distill.yaml"
    if distilled.is_file():
        spec = read_yaml(distilled, "distillation record")
        return "imitation", teacher_label(spec) if isinstance(spec, dict) else None
    config = folder / "config.yaml"
    if config.is_file():
        cfg = read_yaml(config, "config")
        start = cfg.get("init_from") if isinstance(cfg, dict) else None
        if start:
            source = Path(start)
            _, teacher = agent_lineage(source if source.is_dir() else source.parent)
            return "imitation + RL", teacher
    return "RL", None


def _algo_from_zip(model_file: Path) -> str | None:
    try:
        with zipfile.ZipFile(model_file) as z:
            data = z.read("data").decode("utf-8", "replace")
    except (zipfile.BadZipFile, KeyError, OSError):
        raise UserError(f"{model_file}: not an SB3 model file") from None
    for algo in ALGOS:
        if f"{ALGO_MODULES[algo]}." in data:
            return algo
    return None
