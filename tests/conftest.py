"""Session-wide test setup.

MKL's reproducible mode for the whole test process, from before torch loads: an agent loaded after
a training test could no longer pin it (vts_rl/numerics.py), and tests that compare a local with a
Ray run need both sides on the same kernels. Ray's local workers inherit it. tests/test_numerics.py
checks the pin itself in processes without it.
"""

import os

os.environ.setdefault("MKL_CBWR", "COMPATIBLE")
