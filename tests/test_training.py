import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from processes import alive, child_pids

from vts_rl.agents import load_agent
from vts_rl.errors import UserError
from vts_rl.evaluation import run_episode
from vts_rl.training import ConfigError, load_config, train

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted(p for p in (ROOT / "configs").glob("*.yaml") if p.stem.split("_")[0] in ("ppo", "sac", "td3", "tqc"))
SMALL = ["n_envs=2", "env_kwargs.max_episode_steps=200", "eval.freq=400", "eval.episodes=1",
         "eval.env_kwargs.max_episode_steps=200", "checkpoint_freq=400"]


def small(algo):
    extra = ["model_kwargs.n_steps=64", "model_kwargs.batch_size=64"] if algo == "ppo" else \
        ["model_kwargs.learning_starts=100", "model_kwargs.batch_size=64"]
    return SMALL + extra


def test_every_shipped_config_validates():
    # ppo, sac, td3 per task, tqc on the stiffness task and VTS-v0, ppo_robust, ppo on broad_band (two tasks),
    # ppo on VTS-v1 (the imitation agent's student) and on VTSStiffness-v1 (the stiffness task's pure RL)
    assert len(CONFIGS) == 16
    seen = set()
    for path in CONFIGS:
        cfg = load_config(path)
        seen.add((cfg["algo"], cfg["env_id"]))
    tasks = ("vts_rl/VTS-v0", "vts_rl/VTSStiffness-v0", "vts_rl/VTSResidual-v0")
    assert seen == ({(a, t) for a in ("ppo", "sac", "td3") for t in tasks}
                    | {("tqc", "vts_rl/VTSStiffness-v0"), ("tqc", "vts_rl/VTS-v0"), ("ppo", "vts_rl/VTS-v1"),
                       ("ppo", "vts_rl/VTSStiffness-v1")})


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3", "tqc"])
def test_short_training_writes_logs_checkpoints_and_a_model_that_acts(algo, tmp_path):
    cfg = load_config(ROOT / "configs" / f"{algo}_vts.yaml", small(algo) + ["total_timesteps=800"])
    run = train(cfg, tmp_path / "run", command=["pytest"], progress_bar=False)
    for name in ("config.yaml", "command.txt", "meta.json", "final_model.zip", "vecnormalize.pkl", "status.json"):
        assert (run / name).is_file(), name
    assert json.loads((run / "status.json").read_text())["state"] == "done"
    meta = json.loads((run / "meta.json").read_text())
    assert meta["seed"] == 0 and meta["git_commit"]
    latest = json.loads((run / "checkpoints" / "latest.json").read_text())
    assert (run / "checkpoints" / latest["checkpoint"] / "model.zip").is_file()
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run / "tb"))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    for tag in ("vts/rms_tracking_error_deg", "vts/motion_energy_j", "vts/setting_energy_j",
                "vts/stiffness_work_j", "vts/mean_stiffness_nm_per_rad"):
        assert tag in tags, (tag, tags)
    agent = load_agent(run)
    env = gym.make("vts_rl/VTS-v0", max_episode_steps=50)
    ep = run_episode(env, agent, seed=0)
    assert ep.steps == 50 or ep.terminated
    assert np.all(np.isfinite(ep.info["input_torque_nm"]))


def test_tqc_from_sb3_contrib_trains_checkpoints_and_loads_as_an_agent(tmp_path):
    cfg = load_config(ROOT / "configs" / "tqc_stiffness.yaml", small("tqc") + ["total_timesteps=600"])
    run = train(cfg, tmp_path / "run", command=["pytest"], progress_bar=False)
    assert load_agent(run).algo == "tqc"
    bare = tmp_path / "bare" / "model.zip"  # no config.yaml beside it: the algorithm is read from the zip
    bare.parent.mkdir()
    bare.write_bytes((run / "final_model.zip").read_bytes())
    agent = load_agent(bare, env_id="vts_rl/VTSStiffness-v0")  # a bare zip does not say its env
    assert agent.algo == "tqc"
    env = gym.make("vts_rl/VTSStiffness-v0", max_episode_steps=50)
    ep = run_episode(env, agent, seed=0)
    assert ep.steps == 50


def test_config_errors_name_the_key_and_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("env_id: vts_rl/VTS-v0\nalgo: ppo\ntotal_timesteps: 10\nmodel_kwargs: {policy: MlpPolicy}\n"
                   "learning_rate: 0.1\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: unknown key 'learning_rate'"):
        load_config(bad)
    good = ROOT / "configs" / "ppo_vts.yaml"
    for override, fragment in [("n_envs=two", "n_envs must be int"),
                               ("model_kwargs.n_step=3", "unknown key 'model_kwargs.n_step' for PPO"),
                               ("algo=dqn", "algo must be one of"),
                               ("env_kwargs.scenario=windy", "unknown scenario 'windy'"),
                               ("eval.every=3", "unknown key 'eval.every'"),
                               ("model_kwargs.policy_kwargs.activation_fn=nn.Tanh", "activation_fn"),
                               ("env_id=vts_rl/Nope-v0", "is not registered"),
                               ("model_kwargs.learning_rate={linear: [0.001]}", "learning_rate must be a number or"),
                               ("model_kwargs.clip_range={cosine: [0.2, 0.0]}", "clip_range must be a number or"),
                               ("model_kwargs.critic_warmup_steps=-1", "critic_warmup_steps must be a whole number"),
                               ("model_kwargs.critic_warmup_steps=1.5", "critic_warmup_steps must be a whole number"),
                               ("model_kwargs.gamma=[0.9,", r"override 'model_kwargs.gamma': value '\[0.9,' is not "
                                                            "valid YAML")]:
        with pytest.raises(ConfigError, match=fragment) as exc:
            load_config(good, [override])
        assert "\n" not in str(exc.value) and "ppo_vts.yaml" in str(exc.value)
    with pytest.raises(ConfigError, match="no such config file"):
        load_config(tmp_path / "missing.yaml")


def test_linear_schedules_anneal_from_start_to_end():
    from vts_rl.training.config import build_model_kwargs

    cfg = load_config(ROOT / "configs" / "ppo_vts.yaml",
                      ["model_kwargs.learning_rate={linear: [0.001, 0.0001]}",
                       "model_kwargs.clip_range={linear: [0.3, 0.1]}"])
    kwargs = build_model_kwargs(cfg)
    lr, clip = kwargs["learning_rate"], kwargs["clip_range"]
    assert lr(1.0) == pytest.approx(1e-3) and lr(0.5) == pytest.approx(5.5e-4) and lr(0.0) == pytest.approx(1e-4)
    assert clip(1.0) == pytest.approx(0.3) and clip(0.0) == pytest.approx(0.1)
    assert cfg["model_kwargs"]["learning_rate"] == {"linear": [0.001, 0.0001]}  # the saved config stays YAML


def test_unreadable_model_files_are_one_line_errors(tmp_path):
    junk = tmp_path / "junk.zip"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="junk.zip: not an SB3 model file"):
        load_agent(junk, algo="ppo")
    with pytest.raises(UserError, match="no such agent"):
        load_agent(tmp_path / "nothing")


def _params(path):
    with zipfile.ZipFile(path) as z:
        return torch.load(io.BytesIO(z.read("policy.pth")), map_location="cpu")


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_interrupted_run_resumes_to_the_same_result(algo, tmp_path):
    """SIGINT a real training process at a random moment after its first checkpoint, resume it, and
    compare with an uninterrupted run parameter for parameter (SAC and TD3: replay buffer included)."""
    import random

    cfg = str(ROOT / "configs" / f"{algo}_stiffness.yaml")
    # the SIGINT lands 0-0.5 s after the first checkpoint: seconds before the end at either algorithm's speed
    total, first = (3000, 500) if algo == "ppo" else (1200, 300)
    args = small(algo) + [f"total_timesteps={total}", f"checkpoint_freq={first}"]
    cli = [sys.executable, "-m", "vts_rl.cli", "train", cfg, *args, "--no-progress"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    subprocess.run(cli + ["--out", str(tmp_path / "a")], check=True, env=env, capture_output=True)
    proc = subprocess.Popen(cli + ["--out", str(tmp_path / "b")], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    latest = tmp_path / "b" / "checkpoints" / "latest.json"
    deadline = time.time() + 120
    while not latest.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    delay_s = random.uniform(0.0, 0.5)  # a random point of training, said in any failure message
    time.sleep(delay_s)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (delay_s, err.decode())
    status = json.loads((tmp_path / "b" / "status.json").read_text())
    assert status["state"] == "interrupted" and status["timesteps"] < total, delay_s
    assert b"--resume" in err
    subprocess.run([sys.executable, "-m", "vts_rl.cli", "train", "--resume", str(tmp_path / "b"), "--no-progress"],
                   check=True, env=env, capture_output=True)
    a, b = _params(tmp_path / "a" / "final_model.zip"), _params(tmp_path / "b" / "final_model.zip")
    assert all(torch.equal(a[k], b[k]) for k in a), (delay_s, status)
    done = json.loads((tmp_path / "b" / "status.json").read_text())
    assert done == json.loads((tmp_path / "a" / "status.json").read_text()) and done["state"] == "done"


def test_new_run_refuses_to_overwrite_an_existing_one(tmp_path):
    cfg = load_config(ROOT / "configs" / "ppo_stiffness.yaml", small("ppo") + ["total_timesteps=128"])
    train(cfg, tmp_path / "r", progress_bar=False)
    with pytest.raises(UserError, match="already holds a run"):
        train(cfg, tmp_path / "r", progress_bar=False)


def test_seeds_train_as_parallel_processes(tmp_path):
    out = subprocess.run([sys.executable, "-m", "vts_rl.cli", "train", str(ROOT / "configs" / "ppo_stiffness.yaml"),
                          *small("ppo"), "total_timesteps=128", "--seeds", "0-1", "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    for seed in (0, 1):
        meta = json.loads((tmp_path / f"seed_{seed}" / "meta.json").read_text())
        assert meta["seed"] == seed
    assert not torch.equal(*[_params(tmp_path / f"seed_{s}" / "final_model.zip")["mlp_extractor.policy_net.0.weight"]
                             for s in (0, 1)])


def _mean_step_change(model, env_id, steps=300):
    """Mean |mu(s_{t+1}) - mu(s_t)| of the policy mean along one rollout of the deterministic policy."""
    env = gym.make(env_id, reference={"kind": "sine", "frequency_hz": 2.0, "amplitude_deg": 10.0})
    obs, _ = env.reset(seed=1)
    means = []
    for _ in range(steps):
        action, _ = model.predict(obs, deterministic=True)
        means.append(action)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    return float(np.mean(np.abs(np.diff(np.array(means), axis=0))))


def test_smooth_ppo_pairs_stay_inside_one_episode_of_one_env():
    from types import SimpleNamespace

    from vts_rl.training.smooth_ppo import SmoothPPO

    starts = np.zeros((5, 2), dtype=np.float32)
    starts[0, :] = 1
    starts[3, 1] = 1  # env 1 resets before its step 3
    fake = SimpleNamespace(rollout_buffer=SimpleNamespace(episode_starts=starts))
    pairs = SmoothPPO._consecutive_pairs(fake)
    # flat index = env * n_steps + t: env 0 pairs t = 0..3; env 1 pairs t = 0, 1, 3 (not 2 -> 3)
    assert pairs.tolist() == [0, 1, 2, 3, 5, 6, 8]


def test_smooth_ppo_without_weight_is_sb3_ppo_and_with_weight_smooths_the_mean(tmp_path):
    from stable_baselines3 import PPO

    from vts_rl.training.config import build_model_kwargs

    def run(weight):
        cfg = load_config(ROOT / "configs" / "ppo_stiffness.yaml",
                          small("ppo") + ["total_timesteps=3000", f"model_kwargs.temporal_smoothness={weight}",
                                          "model_kwargs.learning_rate=0.003"])
        return train(cfg, tmp_path / f"w{weight}", progress_bar=False)

    plain = run(0.0)
    # the same config through SB3's own PPO class gives the same weights
    cfg = load_config(ROOT / "configs" / "ppo_stiffness.yaml",
                      small("ppo") + ["total_timesteps=3000", "model_kwargs.learning_rate=0.003"])
    cfg["model_kwargs"].pop("temporal_smoothness", None)  # not a key of SB3's PPO
    from vts_rl.training import runner

    original = runner.algo_class
    runner.algo_class = lambda name: PPO
    try:
        sb3 = train(cfg, tmp_path / "sb3", progress_bar=False)
    finally:
        runner.algo_class = original
    a, b = _params(plain / "final_model.zip"), _params(sb3 / "final_model.zip")
    assert all(torch.equal(a[k], b[k]) for k in a)
    smooth = run(20.0)
    jitter_plain = _mean_step_change(load_agent(plain), "vts_rl/VTSStiffness-v0")
    jitter_smooth = _mean_step_change(load_agent(smooth), "vts_rl/VTSStiffness-v0")
    assert jitter_smooth < 0.5 * jitter_plain, (jitter_smooth, jitter_plain)
    assert build_model_kwargs(cfg)["learning_rate"] == 0.003


def test_a_terminated_seeds_launcher_stops_and_checkpoints_every_seed(tmp_path):
    """`kill PID` of `vts-rl train --seeds`: each seed checkpoints and stops, none is left running."""
    cli = [sys.executable, "-m", "vts_rl.cli", "train", str(ROOT / "configs" / "ppo_stiffness.yaml"), *small("ppo"),
           "total_timesteps=10000000", "checkpoint_freq=500", "--seeds", "0-1", "--out", str(tmp_path)]
    proc = subprocess.Popen(cli, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _terminate_seeds_and_check(proc, tmp_path)
    finally:  # a failure leaves nothing running (the seeds run in process groups of their own)
        proc.kill()
        for seed in (0, 1):
            pid_file = tmp_path / f"seed_{seed}.pid"
            if pid_file.exists():
                with contextlib.suppress(ProcessLookupError):
                    os.kill(int(pid_file.read_text()), signal.SIGKILL)


def _terminate_seeds_and_check(proc, tmp_path):
    latest = [tmp_path / f"seed_{s}" / "checkpoints" / "latest.json" for s in (0, 1)]
    deadline = time.time() + 120
    while not all(p.exists() for p in latest) and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    children = child_pids(proc.pid)
    for seed, pid in enumerate(children):  # for the clean-up after a failure
        (tmp_path / f"seed_{seed}.pid").write_text(str(pid))
    assert len(children) == 2
    for pid in children:  # Ctrl-C's process group is the launcher's alone; the session (and so the
        # autogroup in which `nice` acts) is the launcher's, so a nice launcher's seeds stay nice
        assert os.getpgid(pid) != os.getpgid(proc.pid) and os.getsid(pid) == os.getsid(proc.pid)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    for s in (0, 1):
        status = json.loads((tmp_path / f"seed_{s}" / "status.json").read_text())
        assert status["state"] == "interrupted" and status["timesteps"] < 10_000_000
    assert not alive(children), f"outlived its launcher: {alive(children)}"


def test_critic_warmup_trains_the_value_function_alone_then_everything(tmp_path):
    """While no more env steps than critic_warmup_steps were collected only the critic moves (a cloned
    actor survives its untrained critic); afterwards PPO updates the actor as usual."""
    from vts_rl.training.runner import make_envs, new_model

    def config(warmup, steps):
        return load_config(ROOT / "configs" / "ppo_stiffness.yaml",
                           small("ppo") + [f"total_timesteps={steps}", f"model_kwargs.critic_warmup_steps={warmup}"])

    def run(warmup, steps):
        return _params(train(config(warmup, steps), tmp_path / f"w{warmup}", progress_bar=False) / "final_model.zip")

    cfg = config(0, 512)
    start = {k: v.clone() for k, v in new_model(cfg, make_envs(cfg, cfg["seed"])[0]).policy.state_dict().items()}
    frozen = run(10**9, 512)  # 4 rollouts of 128 steps, all within the warmup
    partly = run(256, 512)  # 2 rollouts within the warmup, then 2 ordinary updates
    actor = [k for k in start if not k.startswith(("mlp_extractor.value_net", "value_net"))]
    critic = [k for k in start if k.startswith(("mlp_extractor.value_net", "value_net"))]
    assert actor and critic
    assert all(torch.equal(start[k], frozen[k]) for k in actor)
    assert not all(torch.equal(start[k], frozen[k]) for k in critic)
    assert not all(torch.equal(start[k], partly[k]) for k in actor)
