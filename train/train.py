"""Train an agent from a YAML config: python train/train.py configs/ppo_stiffness.yaml [--seed N] ...

A thin entry point; everything lives in vts_rl (same as `vts-rl train`).
"""

import sys

from vts_rl.cli import main

if __name__ == "__main__":
    sys.exit(main(["train", *sys.argv[1:]]))
