"""Shared test helpers. Tests never depend on the current directory or the network.

Two tiers: ``pytest`` runs the default tier -- every test not marked ``slow`` -- and says how
many slow ones it left out; ``MECHSIM_TESTS=all pytest`` (what ``.ci/run`` does) or an explicit
``-m`` expression runs them too.

One compiled-kernel cache for the whole run: mechsim/solvers/_jit.py keeps it in one folder per
version of the compiled sources (under ``$NUMBA_CACHE_DIR``, else the user's cache folder), so
the in-process tests, every ``mechsim`` subprocess they start and the ``mechsim`` commands run
outside the tests all load the same compiled functions; only the first run after a change of
those sources compiles. Nothing here may set a folder of its own (that would compile twice).
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"
# BLAS single-threaded in the test process as in the mechsim CLI (mechsim/cli/__init__.py): the
# matrices are small, and two OpenBLAS threads on a shared 2-core machine made a 400-DOF modal
# test take 6-15 s instead of 1 s. Must happen before numpy is imported.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402

ALL_TIERS = os.environ.get("MECHSIM_TESTS", "").lower() == "all"


def pytest_collection_modifyitems(config, items):
    """Leave the ``slow`` tests out of the default tier (not when -m or MECHSIM_TESTS=all says otherwise)."""
    if ALL_TIERS or config.getoption("markexpr"):
        return
    slow = [item for item in items if item.get_closest_marker("slow") is not None]
    if slow:
        config.hook.pytest_deselected(items=slow)
        items[:] = [item for item in items if item.get_closest_marker("slow") is None]
        config._mechsim_slow = len(slow)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    count = getattr(config, "_mechsim_slow", 0)
    if count:
        terminalreporter.write_line(f"default tier: {count} slow test(s) left out; MECHSIM_TESTS=all runs them (.ci/run does)")


@pytest.fixture
def write_case(tmp_path):
    """Write dedented YAML text to a case file and return its path."""

    def write(text: str, name: str = "case.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return write


@pytest.fixture
def cli():
    """Invoke the mechsim CLI in-process; returns click's Result (stdout and stderr separate)."""
    from mechsim.cli import main

    def invoke(*args: str):
        runner = CliRunner()
        return runner.invoke(main, [str(a) for a in args], catch_exceptions=False)

    return invoke


def chain_case(masses, stiffnesses, *, grounded=True, damping=0.0) -> str:
    """YAML of a chain ground-k1-m1-k2-m2-... (or free-free when not grounded)."""
    bodies = "\n".join(f"    - {{name: m{i}, mass: {float(m)!r}}}" for i, m in enumerate(masses))
    couplings = []
    start = 0
    if grounded:
        couplings.append(f"    - {{between: [ground, m0], stiffness: {float(stiffnesses[0])!r}, damping: {float(damping)!r}}}")
        start = 1
    for i in range(len(masses) - 1):
        couplings.append(f"    - {{between: [m{i}, m{i + 1}], stiffness: {float(stiffnesses[start + i])!r}, damping: {float(damping)!r}}}")
    return f"model:\n  type: lumped\n  bodies:\n{bodies}\n  couplings:\n" + "\n".join(couplings) + "\n"


def assert_close(actual, desired, rtol=1e-7, atol=0.0):
    np.testing.assert_allclose(actual, desired, rtol=rtol, atol=atol)


_BUNDLED: dict[str, object] = {}


@pytest.fixture(scope="session")
def bundled_result():
    """run_case on a bundled case, once per test session (several tests read the same results)."""
    from mechsim.case import load_case
    from mechsim.pipeline import run_case

    def get(stem: str):
        if stem not in _BUNDLED:
            _BUNDLED[stem] = run_case(load_case(CASES / f"{stem}.yaml"))
        return _BUNDLED[stem]

    return get


_REPORTS: dict[str, tuple[dict, str]] = {}


@pytest.fixture(scope="session")
def bundled_report(bundled_result):
    """(figures, report HTML) of a bundled case, once per test session."""
    from mechsim.report.render import build_figures, render_html

    def get(stem: str):
        if stem not in _REPORTS:
            result = bundled_result(stem)
            figures = build_figures(result)
            _REPORTS[stem] = (figures, render_html(result, figures))
        return _REPORTS[stem]

    return get
