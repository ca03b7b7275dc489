"""The compile decorator of the sampled-data engine: numba when installed, plain Python otherwise.

``cache=True``: compiled once per machine, then loaded from numba's cache. Without numba the same
functions run as plain Python, correct but ~100x slower.
"""

from __future__ import annotations

try:  # numba is optional: fall back to plain Python (same results, much slower)
    import numba

    jit = numba.njit(cache=True, nogil=True)
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    def jit(function):
        return function

    HAVE_NUMBA = False
