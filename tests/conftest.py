"""Shared test helpers. Tests never depend on the current directory or the network."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"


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
