"""The compile decorators of mechsim's solvers: numba when installed, plain Python otherwise.

``cache=True``: compiled once per machine, then loaded from numba's cache. numba invalidates a
cached function only when its own source file changes, not when a function it calls (and links
in) changes in another file; so the cache lives in a folder named after a digest of every source
file whose code the compiled functions contain (:data:`COMPILED_SOURCES`), under
``$NUMBA_CACHE_DIR`` if set, else under the user's cache folder. Without numba the same functions
run as plain Python, correct but ~100x slower.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent.parent
# every module that defines compiled functions (they call one another across these files)
COMPILED_SOURCES = ("solvers/_loop.py", "control/cascade.py", "control/limits.py", "models/elements.py", "rail/_kernels.py",
                    "rail/tangential.py", "rail/_vehicle_kernel.py", "multibody/_kernel.py", "multibody/kinematics.py")


def cache_folder() -> Path:
    """Where the compiled functions of this version of the sources are cached."""
    digest = hashlib.sha256()
    for relative in COMPILED_SOURCES:
        digest.update((_PACKAGE / relative).read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR")
    root = Path(base) if base else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "mechsim" / "numba"
    return root / digest.hexdigest()[:16]


try:  # numba is optional: fall back to plain Python (same results, much slower)
    import numba

    numba.config.CACHE_DIR = str(cache_folder())  # read when each function below is decorated
    jit = numba.njit(cache=True, nogil=True)
    # small laws called in hot loops: inlined at numba's IR level, so a call costs nothing (a call of
    # a compiled function that takes arrays or records otherwise pays reference counting per call)
    inline_jit = numba.njit(cache=True, nogil=True, inline="always")
    # the loop over ticks: without numba's reference-counted memory (it allocates nothing), so no
    # reference count is taken and dropped on the arrays it passes to inlined helpers -- in a loop
    # with branches numba's pruning cannot remove them (measured: 5M4S ~490 -> see benchmarks)
    ticks_jit = numba.njit(cache=True, nogil=True, _nrt=False)
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    def jit(function):
        return function

    inline_jit = ticks_jit = jit
    HAVE_NUMBA = False
