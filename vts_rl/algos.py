"""The algorithms a config may name, and the modules their classes live in (no heavy imports here:
the CLI's argument parser reads them)."""

ALGOS = ("ppo", "sac", "td3", "tqc")
# where each algorithm's class lives (for configs, saved models and their detection)
ALGO_MODULES = {"ppo": "stable_baselines3.ppo", "sac": "stable_baselines3.sac", "td3": "stable_baselines3.td3",
                "tqc": "sb3_contrib.tqc"}
