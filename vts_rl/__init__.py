"""vts_rl: reinforcement-learning benchmark on the Variable Torsion Stiffness actuator.

Importing the package registers its gymnasium environments.
"""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _version

from .numba_cache import use_keyed_numba_cache as _use_keyed_numba_cache

_use_keyed_numba_cache()  # before any module below compiles with cache=True (vts_rl/numba_cache.py)

from .params import DEFAULT_PARAMS, VTSParams  # noqa: E402

try:
    __version__ = _version("vts-rl")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+unknown"

from .envs import register_envs as _register_envs  # noqa: E402

_register_envs()

__all__ = ["VTSParams", "DEFAULT_PARAMS", "__version__"]
