"""Every bundled case validates and runs (pyMOR demos habit)."""

import pytest

from mechsim.case import load_case
from mechsim.pipeline import write_outputs
from tests.conftest import CASES

ALL_CASES = sorted(CASES.glob("*.yaml"))
# the costliest bundled cases (2-4 s each) run in the full tier only; the others in the default one
SLOW_CASES = {"sicomat_5m4s_frf_synthetic", "belt_drive", "stewart_bldc", "emps_identify", "rail_contact_s1002_uic60"}


def test_there_are_cases():
    assert len(ALL_CASES) >= 2


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow) if p.stem in SLOW_CASES else p for p in ALL_CASES],
                         ids=lambda p: p.stem)
def test_case_validates_and_runs(path, tmp_path, bundled_result):
    case = load_case(path)
    result = bundled_result(path.stem)
    assert result.results, f"{path.name} declares no analyses"
    document = write_outputs(result, tmp_path / case.name)
    assert document["case"] == case.name
    assert (tmp_path / case.name / "report.html").is_file()
