"""Environment arguments: the schema `EnvConfig`, validated with one-line errors.

Every keyword of `gym.make("vts_rl/VTS-v0", ...)` is a field of `EnvConfig`;
`EnvConfig.from_kwargs` merges named scenarios (`scenarios.py`) under the explicit
arguments and rejects unknown keys and bad values with a one-line error that names them.
The observation layout is in `observation.py`, the kernel's packing in `packing.py`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from ..errors import UserError, check_number
from ..params import DEFAULT_PARAMS, VTSParams
from ..references import FAMILY_KINDS, Reference, make_reference
from .observation import O_PREVIEW
from .scenarios import MISMATCH_KEYS, NOISE_KEYS, SCENARIOS

MAX_EPISODE_STEPS = 1000  # the registered ids' time limit: 10 s at the default 100 Hz

MODES = ("full", "stiffness", "residual")
# "quadratic": r = -cost; "log": r = -log(1 + cost), which keeps the small differences near the
# optimum visible beside the huge costs near a resonance (a training aid; same optimum per step).
REWARD_SHAPES = ("quadratic", "log")
MODE_FULL, MODE_STIFFNESS, MODE_RESIDUAL = range(3)

FAMILY_KEYS = ("kinds", "frequency_hz", "amplitude_deg")


def _default_family():
    return {"kinds": ["sine"], "frequency_hz": [1.0, 3.0], "amplitude_deg": [10.0, 10.0]}


def _fail(key: str, message: str):
    raise UserError(f"VTS env: {key} {message}")


# the wording of each choice's error, as the env has always written it
_CHOICE_MESSAGES = {
    "mode": "must be one of {allowed}, got {value!r}",
    "reward_shape": "must be one of {allowed}, got {value!r}",
    "initial_state": "must be 'reference' or 'rest', got {value!r}",
    "baseline_stiffness": "must be 'antiresonance' or 'second_mode', got {value!r}",
    "baseline_friction_compensation": "must be one of auto, none, measured, sampled, got {value!r}",
    "render_mode": "must be None, 'rgb_array' or 'human', got {value!r}",
}


@dataclass(frozen=True)
class EnvConfig:
    """All environment arguments (documented in `VTSEnv`'s docstring)."""

    mode: str = "full"
    params: VTSParams = DEFAULT_PARAMS
    control_hz: float = 100.0
    substep_s: float = 1e-3
    reference: Mapping[str, Any] | Reference | None = None
    reference_family: dict = field(default_factory=_default_family)
    friction: bool = False
    friction_scale_range: tuple[float, float] | list[float] | None = None
    mismatch: dict = field(default_factory=dict)
    sensor_noise: dict = field(default_factory=dict)
    action_delay_steps: int = 0
    initial_state: str = "reference"
    initial_perturbation_rad: float = math.radians(0.5)
    initial_stiffness_nm_per_rad: object = None
    tracking_weight: float = 1.0
    energy_weight: float = 1.0
    tracking_scale_rad: float = math.radians(1.0)
    energy_scale_w: float = 15.0
    reward_shape: str = "quadratic"
    max_link_angle_rad: float = 1.0
    max_torsion_rad: float = 1.0
    max_velocity_rad_per_s: float = 50.0
    termination_penalty: float = 100.0
    preview_steps: int = 5
    preview_stride: int = 2
    preview_horizon_s: float | None = None
    residual_torque_nm: float = 20.0
    residual_stiffness_nm_per_rad: float = 50.0
    baseline_stiffness: str = "antiresonance"
    baseline_friction_compensation: str = "auto"
    baseline_dk_terms: bool = True
    max_episode_steps: int | None = None
    render_mode: str | None = None
    scenario: object = None

    # ----- derived -----
    @property
    def period_s(self) -> float:
        return 1.0 / self.control_hz

    @property
    def n_substeps(self) -> int:
        return max(1, int(round(self.period_s / self.substep_s)))

    @property
    def dt_sub_s(self) -> float:
        return self.period_s / self.n_substeps

    @property
    def mode_index(self) -> int:
        return MODES.index(self.mode)

    @property
    def preview_stride_steps(self) -> int:
        """Control steps between previewed angles: preview_horizon_s / preview_steps periods where the
        horizon is given, else preview_stride."""
        if self.preview_horizon_s is None:
            return self.preview_stride
        return int(round(self._horizon_stride()))

    def _horizon_stride(self) -> float:
        """preview_horizon_s / preview_steps in control periods (validated to be a whole number >= 1)."""
        assert self.preview_horizon_s is not None
        return self.preview_horizon_s * self.control_hz / self.preview_steps

    @property
    def preview_span_s(self) -> float:
        """How far ahead the last previewed angle lies [s]."""
        return self.preview_steps * self.preview_stride_steps * self.period_s

    @property
    def obs_dim(self) -> int:
        return O_PREVIEW + self.preview_steps + 1

    @property
    def action_dim(self) -> int:
        return 1 if self.mode == "stiffness" else 2

    @property
    def friction_mode(self) -> str:
        """The baseline's friction compensation actually used."""
        if self.baseline_friction_compensation == "auto":
            return "sampled" if self.friction else "none"
        return self.baseline_friction_compensation

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> "EnvConfig":
        """Merge the named scenario (if any) under the explicit kwargs, then validate."""
        known = {f.name for f in dataclasses.fields(cls)}
        for key in kwargs:
            if key not in known:
                raise UserError(f"VTS env: unknown argument {key!r}; known: {', '.join(sorted(known))}")
        merged: dict[str, Any] = {}
        scenario = kwargs.get("scenario")
        names = [scenario] if isinstance(scenario, str) else scenario if isinstance(scenario, (list, tuple)) else None
        if scenario is not None and (names is None or not all(isinstance(n, str) for n in names)):
            raise UserError(f"VTS env: scenario must be a scenario name or a list of them, got {scenario!r}")
        for name in names or []:
            if name not in SCENARIOS:
                raise UserError(f"VTS env: unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
            for key, value in copy.deepcopy(SCENARIOS[name]).items():
                if key == "params" and "params" in merged:
                    merged["params"] = {**merged["params"], **value}
                else:
                    merged[key] = value
        for key, value in kwargs.items():
            if key == "params" and isinstance(value, dict) and isinstance(merged.get("params"), dict):
                merged["params"] = {**merged["params"], **value}
            else:
                merged[key] = value
        params = merged.get("params", DEFAULT_PARAMS)
        if isinstance(params, dict):
            merged["params"] = DEFAULT_PARAMS.replace(**params)
        elif not isinstance(params, VTSParams):
            raise UserError(f"VTS env: params must be a dict of VTSParams fields or a VTSParams, got {params!r}")
        if merged.get("preview_horizon_s") is not None and "preview_stride" in kwargs:
            raise UserError("VTS env: preview_stride and preview_horizon_s both given; the horizon sets the stride "
                             "(pass preview_horizon_s=None to give preview_stride)")
        if isinstance(merged.get("scenario"), list):
            merged["scenario"] = tuple(merged["scenario"])
        config = cls(**merged)
        config.validate()
        return config

    def validate(self) -> None:
        """Raise a one-line ValueError naming the first bad argument and its value."""
        self._validate_numbers()
        self._validate_choices()
        k0 = self.initial_stiffness_nm_per_rad
        p = self.params
        if k0 is not None and (isinstance(k0, bool) or not isinstance(k0, (int, float))
                               or not p.stiffness_min_nm_per_rad <= k0 <= p.stiffness_max_nm_per_rad):
            _fail("initial_stiffness_nm_per_rad", f"must be None or within [{p.stiffness_min_nm_per_rad}, "
                  f"{p.stiffness_max_nm_per_rad}] Nm/rad, got {k0!r}")
        if self.reference is not None:
            make_reference(self.reference)
        self._validate_family()
        self._validate_tables()
        self._validate_friction_scale()
        if self.max_episode_steps is not None:
            check_number(self.max_episode_steps, "VTS env: max_episode_steps", integer=True, low=1)

    def _validate_numbers(self) -> None:
        for key in ("control_hz", "substep_s", "tracking_scale_rad", "energy_scale_w", "max_link_angle_rad",
                    "max_torsion_rad", "max_velocity_rad_per_s", "residual_torque_nm",
                    "residual_stiffness_nm_per_rad"):
            check_number(getattr(self, key), f"VTS env: {key}", low=0, low_open=True)
        for key in ("tracking_weight", "energy_weight", "termination_penalty", "initial_perturbation_rad"):
            check_number(getattr(self, key), f"VTS env: {key}", low=0)
        if self.substep_s > self.period_s:
            _fail("substep_s", f"must not exceed the control period {self.period_s} s, got {self.substep_s!r}")
        for key in ("action_delay_steps", "preview_steps", "preview_stride"):
            check_number(getattr(self, key), f"VTS env: {key}", integer=True, low=1 if key == "preview_stride" else 0)
        self._validate_preview_horizon()
        for key in ("friction", "baseline_dk_terms"):
            if not isinstance(getattr(self, key), bool):
                _fail(key, f"must be true or false, got {getattr(self, key)!r}")

    def _validate_preview_horizon(self) -> None:
        horizon = self.preview_horizon_s
        if horizon is None:
            return
        check_number(horizon, "VTS env: preview_horizon_s", low=0, low_open=True)
        if self.preview_steps < 1:
            _fail("preview_horizon_s", f"needs preview_steps >= 1, got preview_steps={self.preview_steps!r}")
        stride = self._horizon_stride()
        if abs(stride - round(stride)) > 1e-6 or round(stride) < 1:
            _fail("preview_horizon_s", f"must be a whole number (>= 1) of control periods per previewed angle: "
                  f"{horizon!r} s over {self.preview_steps} angles at {self.control_hz} Hz is {stride:.4g} "
                  "periods each")

    def _validate_choices(self) -> None:
        choices = (("mode", MODES), ("reward_shape", REWARD_SHAPES), ("initial_state", ("reference", "rest")),
                   ("baseline_stiffness", ("antiresonance", "second_mode")),
                   ("baseline_friction_compensation", ("auto", "none", "measured", "sampled")),
                   ("render_mode", (None, "rgb_array", "human")))
        for key, allowed in choices:
            value = getattr(self, key)
            if value not in allowed:
                _fail(key, _CHOICE_MESSAGES[key].format(allowed=allowed, value=value))

    def _validate_tables(self) -> None:
        for key, allowed in (("mismatch", MISMATCH_KEYS), ("sensor_noise", NOISE_KEYS)):
            table = getattr(self, key)
            if not isinstance(table, dict):
                _fail(key, f"must be a mapping, got {table!r}")
            for name, value in table.items():
                if name not in allowed:
                    _fail(key, f"has no key {name!r}; known: {', '.join(allowed)}")
                check_number(value, f"VTS env: {key}.{name}", low=0, high=0.9 if key == "mismatch" else None)

    def _validate_friction_scale(self) -> None:
        rng = self.friction_scale_range
        if rng is None:
            return
        if not isinstance(rng, (list, tuple)) or len(rng) != 2:
            _fail("friction_scale_range", f"must be None or [low, high], got {rng!r}")
        for value in rng:
            check_number(value, "VTS env: friction_scale_range entry", low=0)
        if rng[0] > rng[1]:
            _fail("friction_scale_range", f"must be [low, high] with low <= high, got {rng!r}")
        if not self.friction:
            _fail("friction_scale_range", f"scales the plant's drive friction: it needs friction: true, got {rng!r} "
                  "with friction: false")

    def _validate_family(self) -> None:
        fam = self.reference_family
        if not isinstance(fam, dict):
            raise UserError(f"VTS env: reference_family must be a mapping, got {fam!r}")
        for key in fam:
            if key not in FAMILY_KEYS:
                raise UserError(f"VTS env: reference_family has no key {key!r}; known: {', '.join(FAMILY_KEYS)}")
        kinds = fam.get("kinds", ["sine"])
        if not kinds or any(k not in FAMILY_KINDS for k in kinds):
            raise UserError(f"VTS env: reference_family.kinds must be a non-empty list from "
                             f"{sorted(FAMILY_KINDS)}, got {kinds!r}")
        for key in ("frequency_hz", "amplitude_deg"):
            rng = fam.get(key, [1.0, 3.0] if key == "frequency_hz" else [10.0, 10.0])
            if (not isinstance(rng, (list, tuple)) or len(rng) != 2
                    or not all(isinstance(v, (int, float)) and math.isfinite(v) and v > 0 for v in rng)
                    or rng[0] > rng[1]):
                raise UserError(f"VTS env: reference_family.{key} must be [low, high] with 0 < low <= high, "
                                 f"got {rng!r}")
