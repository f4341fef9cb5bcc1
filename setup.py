"""Build step that puts the shipped suites, configs and agents into the wheel.

Everything else is in pyproject.toml. `vts_rl/shipped.py` finds these copies
under `vts_rl/data/shipped/` when the package is not a checkout, so that an
installed wheel runs `vts-rl benchmark --out DIR` from any folder.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
# (source folder, glob): the suites and training configs, and the shipped agents' files
# (distill.yaml: how a distilled agent learned, its teacher, which the reports label it with)
SHIPPED = (("configs", "*.yaml"), ("configs", "distill/*.yaml"), ("agents", "README.md"), ("agents", "**/*.zip"),
           ("agents", "**/*.pkl"), ("agents", "**/config.yaml"), ("agents", "**/meta.json"),
           ("agents", "**/command.txt"), ("agents", "**/distill.yaml"))


class BuildWithShippedData(build_py):
    def run(self):
        super().run()
        target = Path(self.build_lib) / "vts_rl" / "data" / "shipped"
        for folder, pattern in SHIPPED:
            for src in sorted((HERE / folder).glob(pattern)):
                dst = target / src.relative_to(HERE)
                dst.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dst)


setup(cmdclass={"build_py": BuildWithShippedData})
