"""The structure the system interface promises, checked on the source: element kinds live only in
their classes, the cascade law is written once, and analyses import no file readers."""

import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "mechsim"


def sources(exclude=()):
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE).as_posix()
        if relative not in exclude:
            yield relative, path.read_text(encoding="utf-8")


def test_no_element_kind_codes_outside_the_element_classes():
    """Kinds are classes with their laws; no integer kind codes, no kind names compared elsewhere."""
    codes = re.compile(r"\b(COULOMB|BACKLASH|END_STOP|POWER_DAMPER|COMMUTATION|PIECEWISE_LINEAR|KIND_NAMES|MODE_NAMES)\b")
    compared = re.compile(r"\bkind\s*(==|!=)\s*\d|\bkind\s+in\s*\(\s*\d")
    found = []
    for relative, text in sources(exclude={"models/elements.py"}):
        for number, line in enumerate(text.splitlines(), 1):
            if codes.search(line) or compared.search(line):
                found.append(f"{relative}:{number}: {line.strip()}")
    assert found == []


def test_the_cascade_law_is_written_once():
    """Anti-windup and the integrators of the speed and current loops appear only in the one
    controller definition; solvers, frequency analysis and benchmarks call it."""
    law = re.compile(r"\bwindup\s*=|speed_integrator\s*\+=|current_integrator\s*\+=|\bki_step\b")
    found = [f"{relative}:{n}" for relative, text in sources(exclude={"control/cascade.py"})
             for n, line in enumerate(text.splitlines(), 1) if law.search(line) and not line.lstrip().startswith("#")]
    assert found == []
    benchmark = (PACKAGE.parent / "benchmarks" / "simulate.py").read_text(encoding="utf-8")
    assert "cascade_tick" in benchmark and not law.search(benchmark)


def test_analyses_and_models_read_no_files():
    """Analyses take systems and arrays; models take parameters: neither imports mechsim.io."""
    found = [relative for relative, text in sources() if relative.startswith(("analysis/", "models/", "solvers/", "control/"))
             and re.search(r"from \.\.io\b|import mechsim\.io|from mechsim\.io", text)]
    assert found == []
