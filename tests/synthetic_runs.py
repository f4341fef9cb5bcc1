"""Synthetic benchmark rows and agent seed runs for the verdict and target tests (one source for both)."""

from pathlib import Path

import yaml

from vts_rl.benchmark.suite import Method

GATE_DEG = 1.5  # the synthetic cases' tracking gate [deg]


def row(method: str, scenario: str, reference: str, energy_j: float, rms_deg: float, terminated: int = 0,
        seed: int = 0, gate_deg: float = GATE_DEG) -> dict:
    """One benchmark row in the report's schema: ``energy_j`` [J], ``rms_deg`` [deg], with its gate [deg]
    (`benchmark.gate.annotate`)."""
    kind = "optimal" if method == "optimal" else "agent" if "/" in method else "baseline"
    return {"method": method, "kind": kind, "scenario": scenario, "reference": reference, "seed": seed,
            "total_energy_j": energy_j, "rms_error_deg": rms_deg, "terminated": terminated, "gate_deg": gate_deg,
            "reference_rms_deg": 10.0 * gate_deg,
            "passed": not terminated and rms_deg <= gate_deg}


def agent_seed_runs(root: Path, group: str, seeds) -> list[Method]:
    """One agent method per training seed, ``root/group/seed_<s>``: a config.yaml equal but for the seed
    (what makes them one seed group) and an empty final_model.zip (verdicts never load it)."""
    methods = []
    for s in seeds:
        folder = root / group / f"seed_{s}"
        folder.mkdir(parents=True)
        (folder / "config.yaml").write_text(yaml.safe_dump({"algo": "ppo", "env_id": "vts_rl/VTS-v0", "seed": s}))
        (folder / "final_model.zip").write_bytes(b"")
        methods.append(Method(f"{group}/seed_{s}", "agent", "vts_rl/VTS-v0", "test agent", str(folder), s))
    return methods
