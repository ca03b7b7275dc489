"""case -> system -> analyses -> results. The pipeline wires; it holds no physics.

>>> from mechsim import load_case                      # doctest: +SKIP
>>> result = run_case(load_case("cases/sicomat_5m4s.yaml"))  # doctest: +SKIP
>>> result.results["modal"].first_flexible().frequency_hz    # doctest: +SKIP
80.6...
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

from .case import Case
from .errors import AnalysisError, MechsimError
from .models import build_system


@dataclass(frozen=True, eq=False)
class CaseResult:
    """Everything one case produced: the system and one result object per analysis."""

    case: Case
    system: Any
    results: dict[str, Any]
    wall_times: dict[str, float] = field(default_factory=dict)


def _modal(case: Case, system: Any, spec) -> Any:
    from .analysis.modal import modal_analysis

    return modal_analysis(
        system.linear,
        modes=spec.modes,
        damped=spec.damped,
        rigid_body_modes=getattr(system, "rigid_body_modes", None),
    )


# analysis key in the case -> runner(case, system, spec) -> result; run in this order
ANALYSES: dict[str, Callable[[Case, Any, Any], Any]] = {
    "modal": _modal,
}


def build(case: Case) -> Any:
    """The System of a case."""
    return build_system(case.model)


def run_analysis(name: str, case: Case, system: Any, spec: Any) -> Any:
    try:
        return ANALYSES[name](case, system, spec)
    except MechsimError:
        raise
    except (ArithmeticError, ValueError, RuntimeError) as exc:  # numerical failures inside libraries
        raise AnalysisError(f"{name} analysis failed: {exc}") from exc


def run_case(case: Case, *, only: tuple[str, ...] | None = None, progress: Callable[[str], None] | None = None) -> CaseResult:
    """Run every analysis the case declares (or only those named in ``only``)."""
    system = build(case)
    results: dict[str, Any] = {}
    wall: dict[str, float] = {}
    for name in ANALYSES:
        spec = getattr(case.analyses, name, None)
        if spec is None or (only is not None and name not in only):
            continue
        if progress:
            progress(name)
        start = time.perf_counter()
        results[name] = run_analysis(name, case, system, spec)
        wall[name] = time.perf_counter() - start
    return CaseResult(case=case, system=system, results=results, wall_times=wall)


def summary(case_result: CaseResult) -> dict:
    """The machine-readable summary of a run (``summary.json``)."""
    from . import __version__

    case = case_result.case
    document: dict[str, Any] = {
        "case": case.name,
        "status": "passed",
        "mechsim_version": __version__,
        "case_file": str(case.path) if case.path else None,
        "case_digest": case.digest,
        "analyses": {},
        "wall_time_s": dict(case_result.wall_times),
    }
    for name, result in case_result.results.items():
        document["analyses"][name] = result.to_dict()
    return document


def write_outputs(case_result: CaseResult, output_dir) -> dict[str, Any]:
    """Write summary.json, result tables and report.html into ``output_dir``, all or nothing."""
    from pathlib import Path

    from .io.results import dumps, staged_directory
    from .report.render import build_figures, render_html

    document = summary(case_result)
    figures = build_figures(case_result)
    html = render_html(case_result, figures)
    with staged_directory(Path(output_dir)) as staging:
        (staging / "summary.json").write_text(dumps(document), encoding="utf-8")
        for name, result in case_result.results.items():
            table = result.to_pandas()
            table.to_csv(staging / f"{name}.csv", float_format="%.10g", lineterminator="\n")
        (staging / "report.html").write_text(html, encoding="utf-8")
    return document
