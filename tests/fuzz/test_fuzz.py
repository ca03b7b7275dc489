"""The fuzz suite (issue 18): mutated case files and measurement files through every command.

The default run takes a small seeded sample; the extended run, ``MECHSIM_FUZZ_INPUTS=3000
python -m pytest -m fuzz tests/fuzz`` (what nightly CI runs: ``.ci/nightly``), takes that many inputs (two thirds cases, one third
measurement files) and writes its figures to ``MECHSIM_FUZZ_REPORT`` (default
``output/fuzz/summary.json``). Either fails on any internal error, traceback, hang (a command
over 60 s), message without its location or with raw library text, leaked warning, or an
acceptance passed on measured data covering less than the threshold of the simulated span.
The inputs are rebuilt from the seed and their number alone: ``python -m tests.fuzz.campaign
--only case:1234`` reruns one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from tests.conftest import ROOT

from .harness import DEFECTS, campaign

SEED = 20261215


def _defects(figures) -> str:
    lines = []
    for o in figures.defects:
        lines.append(f"{o.input} {o.command}: {o.category} ({o.base}: {o.mutation})\n    " + o.message.replace("\n", "\n    "))
    return "\n".join(lines)


def test_seeded_sample_of_mutated_inputs(tmp_path):
    """A few cases and measurement files of the campaign, in the default run (about 30 s)."""
    figures = campaign(SEED, 10, 4, tmp_path, every_run=0, warm=())
    assert figures.inputs == 14
    assert figures.commands > figures.inputs  # valid mutants went on to the analysis commands
    assert figures.categories["rejected"] > 0  # and the mutations reach the checks
    assert not figures.defects, _defects(figures)


@pytest.mark.fuzz
@pytest.mark.slow
def test_extended_campaign():
    """``MECHSIM_FUZZ_INPUTS`` (at least 3,000 for the nightly run) inputs; ``MECHSIM_FUZZ_JOBS``
    of them at a time (default 1)."""
    total = int(os.environ.get("MECHSIM_FUZZ_INPUTS", "0"))
    if total <= 0:
        pytest.skip("the extended fuzz campaign runs with MECHSIM_FUZZ_INPUTS set (nightly CI: .ci/nightly, 3000 inputs)")
    jobs = int(os.environ.get("MECHSIM_FUZZ_JOBS", "1"))
    report = Path(os.environ.get("MECHSIM_FUZZ_REPORT", ROOT / "output" / "fuzz" / "summary.json"))
    cases = (2 * total) // 3
    import tempfile

    with tempfile.TemporaryDirectory(prefix="mechsim-fuzz-") as scratch:
        figures = campaign(SEED, cases, total - cases, Path(scratch), every_run=25, jobs=jobs)
    document = figures.to_dict()
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
    print(json.dumps({k: v for k, v in document.items() if k != "defects"}, indent=2))
    assert figures.inputs == total
    assert not [o for o in figures.defects if o.category in DEFECTS], _defects(figures)
