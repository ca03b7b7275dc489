"""The Python API: a case (a file, or text) in, typed result objects out -- what the CLI calls.

Every function takes a :class:`~mechsim.case.Case` (or the path of a case file) and runs the same
pipeline step as ``mechsim run`` (:mod:`mechsim.pipeline`); each returns a frozen result object
whose fields carry their units, with ``to_dict()`` (what ``--json`` prints) and ``to_pandas()``
where the result is a table.

>>> import mechsim
>>> text = '''
... name: two_masses
... model:
...   type: lumped
...   bodies: [{name: m1, mass: 1 kg}, {name: m2, mass: 1 kg}]
...   couplings:
...     - {between: [ground, m1], stiffness: 1.0e4 N/m, damping: 20 N*s/m}
...     - {between: [m1, m2], stiffness: 1.0e4 N/m, damping: 20 N*s/m}
...   inputs: [{name: F, force_on: m1}]
...   outputs: [{name: x2, position_of: m2}]
... '''
>>> case = mechsim.case_from_text(text)
>>> modes = mechsim.modal_analysis(case, damped=False)
>>> [round(m.frequency_hz, 3) for m in modes.modes]  # closed form: sqrt(k/m (3 -+ sqrt(5)) / 2) / (2 pi)
[9.836, 25.752]
>>> reduced = mechsim.reduce(case, method="modal", order=1, responses=False)
>>> reduced.order, abs(reduced.dc_gain_error) < 1e-12  # modal truncation with static correction keeps G(0)
(2, True)

A simulation runs what the case's ``analyses.simulate`` says; its runs hold named signals:

>>> step = mechsim.case_from_text(text + '''
... analyses:
...   simulate: {duration: 2 s, output_step: 1 ms, disturbances: [{input: F, signal: {type: step, value: 1 N}}]}
... ''')
>>> run = mechsim.simulate(step).runs["run"]
>>> run.unit("x2"), round(float(run["x2"][-1]) * 1e4, 3)  # at rest: x2 = x1 = F / k = 1e-4 m
('m', 1.0)
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Callable

from .case import Case, case_from_text, load_case

if TYPE_CHECKING:
    from .analysis.compare import ComparisonResult
    from .analysis.frequency import FrequencyResult
    from .analysis.identify import IdentificationResult
    from .analysis.kinematics import KinematicsResult
    from .analysis.modal import ModalResult
    from .analysis.simulate import SimulationSet
    from .analysis.tune import TuneResult
    from .models.system import System
    from .pipeline import CaseResult
    from .reduction.base import ReductionResult
    from .sweep import SweepPlan, SweepResult

__all__ = ["Case", "load_case", "case_from_text", "run_case", "build_system", "simulate", "modal_analysis", "reduce",
           "frequency_analysis", "tune", "compare", "identify", "kinematics", "rail_contact", "critical_speed", "write_outputs",
           "plan_sweep", "run_sweep"]


def _case(case: Case | str | os.PathLike) -> Case:
    return case if isinstance(case, Case) else load_case(case)


def run_case(case: Case | str | os.PathLike, *, only: tuple[str, ...] | None = None,
             progress: Callable[[str], None] | None = None, keep_going: bool = False) -> CaseResult:
    """Every analysis the case declares (or only those in ``only``), in the pipeline's order;
    ``keep_going``: an analysis that fails is recorded in ``failed`` and the others still run."""
    from .pipeline import run_case as run

    return run(_case(case), only=only, progress=progress, keep_going=keep_going)


def build_system(case: Case | str | os.PathLike) -> System:
    """The case's model as a :class:`~mechsim.models.system.System` (files it names are read)."""
    from .pipeline import build_system as build

    return build(_case(case))


def simulate(case: Case | str | os.PathLike, *, run: str | None = None,
             progress: Callable[[float], None] | None = None) -> SimulationSet:
    """The runs of the case's ``analyses.simulate`` (only the one named ``run`` if given).

    ``progress(fraction)`` is called during runs expected to take more than ~2 s."""
    from .case.schema import simulation_runs
    from .errors import CaseError
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    runs = simulation_runs(case.analyses.simulate)
    if not runs:
        raise CaseError([case.problem("analyses", "the case has no analyses.simulate section")])
    if run is not None:
        chosen = tuple(spec for name, spec in runs if name == run)
        if not chosen:
            raise CaseError([case.problem("analyses.simulate", f"no run named {run!r}; runs: {', '.join(n for n, _ in runs)}")])
        spec = chosen[0]
    else:
        spec = case.analyses.simulate
    return run_analysis("simulate", case, build(case), spec, progress=progress)


def modal_analysis(case: Case | str | os.PathLike, *, modes: int | None = None, damped: bool | None = None) -> ModalResult:
    """Natural frequencies [Hz], damping ratios and shapes of the case's linear model; ``modes``
    and ``damped`` override its ``analyses.modal`` settings."""
    import dataclasses

    from .case.schema import ModalSpec
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    spec = case.analyses.modal or ModalSpec()
    if modes is not None:
        spec = dataclasses.replace(spec, modes=modes)
    if damped is not None:
        spec = dataclasses.replace(spec, damped=damped)
    return run_analysis("modal", case, build(case), spec)


def reduce(case: Case | str | os.PathLike, *, method: str, order: int | None = None, tol: float | None = None,
           fmax: float | None = None, merge: tuple[tuple[str, ...], ...] | None = None,
           responses: bool = True) -> ReductionResult:
    """A reduced model of the case with its measured error (``method``: balanced, balanced-dc,
    modal, lumping; exactly one of ``order``, ``tol``, ``fmax`` [Hz] or ``merge``).
    ``responses``: also the frequency and step responses of both models (for plots)."""
    from .case.schema import ReduceSpec
    from .errors import ArgumentError
    from .pipeline import build_system as build
    from .pipeline import reduction_problem, run_step
    from .reduction import reduce_system

    case = _case(case)
    spec = ReduceSpec(method=method, order=order, tol=tol, fmax=fmax, merge=merge)
    system = build(case)
    problem = reduction_problem(system, spec)
    if problem is not None:
        raise ArgumentError(*problem)
    return run_step("reduce", lambda: reduce_system(system, case.model, spec, responses=responses))


def frequency_analysis(case: Case | str | os.PathLike, *, loops: tuple[str, ...] | None = None) -> FrequencyResult:
    """Margins, crossovers, bandwidths and steps of the case's control loops (``loops``: speed,
    position; default the case's ``analyses.frequency.loops``, without position when the case has
    no position loop)."""
    from .case.schema import FrequencySpec
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    spec = FrequencySpec(loops=loops) if loops else (case.analyses.frequency or FrequencySpec())
    control = case.spec.control
    if control is not None and control.position is None:
        spec = FrequencySpec(loops=tuple(name for name in spec.loops if name != "position") or ("speed",))
    return run_analysis("frequency", case, build(case), spec)


def tune(case: Case | str | os.PathLike, *, method: str | None = None) -> TuneResult:
    """SICOMAT's controller tuning of the case (``method``: frequency or time; default the case's
    ``analyses.tune.method``) with what the tuned gains achieve on the complete model."""
    import dataclasses

    from .case.schema import TuneSpec
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    spec = case.analyses.tune or TuneSpec()
    if method is not None:
        spec = dataclasses.replace(spec, method=method)
    return run_analysis("tune", case, build(case), spec)


def compare(case: Case | str | os.PathLike, simulation: SimulationSet | None = None) -> ComparisonResult:
    """The case's simulation against its measurement, with the acceptance checks (the simulation
    is run unless given)."""
    from .errors import CaseError
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    if case.spec.measurement is None:
        raise CaseError([case.problem("measurement", "the case has no measurement to compare with")])
    system = build(case)
    if simulation is None:
        simulation = run_analysis("simulate", case, system, case.analyses.simulate)
    return run_analysis("compare", case, system, case.spec.measurement, {"simulate": simulation})


def identify(case: Case | str | os.PathLike, *, method: str | None = None, friction: str | None = None) -> IdentificationResult:
    """Physical parameters of the case's model from its measurement, as ``analyses.identify``
    says (``method``: idim-ls, output-error or frf; ``friction``: symmetric or asymmetric, an
    IDIM-LS option; both override the case), with their standard deviations, the fit on the
    estimation record and on the validation record."""
    from .errors import CaseError
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    if case.analyses.identify is None:
        raise CaseError([case.problem("analyses", "the case has no analyses.identify section")])
    return run_analysis("identify", case, build(case), case.analyses.identify, method=method, friction=friction)


def critical_speed(case: Case | str | os.PathLike, *, nonlinear: bool | None = None):
    """Hunting stability of the case's rail vehicle (its ``analyses.critical_speed``, defaults if
    absent): eigenvalues vs speed, linear critical speed and hunting frequency, and with
    ``nonlinear`` (default: as the case says) the non-linear critical speed by simulation.
    Returns a :class:`~mechsim.rail.stability.CriticalSpeedResult`."""
    import dataclasses

    from .case.rail_vehicle import CriticalSpeedSpec
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    spec = case.analyses.critical_speed or CriticalSpeedSpec()
    if nonlinear is False:
        spec = dataclasses.replace(spec, nonlinear=None)
    elif nonlinear and spec.nonlinear is None:
        from .errors import CaseError

        raise CaseError([case.problem("analyses.critical_speed", "the non-linear critical speed needs "
                                      "analyses.critical_speed.nonlinear (low and high speeds)")])
    return run_analysis("critical_speed", case, build(case), spec)


def kinematics(case: Case | str | os.PathLike, *, pose=None, lengths=None, all_solutions: bool | None = None) -> KinematicsResult:
    """Kinematics of the case's Stewart platform: ``pose`` (x, y, z [m], rx, ry, rz [rad] fixed-axis
    angles) or six leg ``lengths`` [m] (default: the case's ``analyses.kinematics``); inverse
    lengths and Jacobian condition, damped-Newton forward solution from the initial pose, and with
    ``all_solutions`` every real forward solution."""
    import dataclasses

    from .case.schema import KinematicsSpec
    from .errors import CaseError
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    if pose is not None and lengths is not None:
        raise CaseError([case.problem("analyses.kinematics", "give a pose or leg lengths, not both")])
    if pose is not None:
        pose = tuple(float(x) for x in pose)
        if len(pose) != 6:
            raise CaseError([case.problem("analyses.kinematics", f"a pose is x, y, z, rx, ry, rz: six numbers, got {len(pose)}")])
        spec = KinematicsSpec(position=pose[:3], orientation=pose[3:], all=bool(all_solutions))
    elif lengths is not None:
        spec = KinematicsSpec(lengths=tuple(float(x) for x in lengths), all=bool(all_solutions))
    elif case.analyses.kinematics is not None:
        spec = case.analyses.kinematics
        if all_solutions is not None:
            spec = dataclasses.replace(spec, all=all_solutions)
    else:
        raise CaseError([case.problem("analyses", "give a pose or leg lengths (the case has no analyses.kinematics)")])
    if case.model.type != "stewart":
        raise CaseError([case.problem("model.type", f"kinematics is of a Stewart platform, not of a {case.model.type} model")])
    return run_analysis("kinematics", case, build(case), spec)


def rail_contact(case: Case | str | os.PathLike):
    """Contact geometry of the case's wheel/rail pair (``analyses.contact_geometry``; its defaults
    when the case has none): delta r, contact angles, contact points vs lateral displacement,
    equivalent conicity (EN 15302) and Klingel's wavelength, one result per entry."""
    from .case.schema import ContactGeometrySpec
    from .errors import CaseError
    from .pipeline import build_system as build
    from .pipeline import run_analysis

    case = _case(case)
    if case.model.type != "rail_contact":
        raise CaseError([case.problem("model.type", f"contact geometry is of a wheel/rail pair (rail_contact), not of a "
                                                    f"{case.model.type} model")])
    spec = case.analyses.contact_geometry
    if spec is None:
        if case.spec.contact is None and case.model.inclination is None:
            raise CaseError([case.problem("model", "give model.inclination (or analyses.contact_geometry entries with "
                                                   "their own)")])
        spec = ContactGeometrySpec()
    return run_analysis("contact_geometry", case, build(case), spec)


def write_outputs(result: CaseResult, output_dir: str | os.PathLike, *, pdf: bool = False) -> dict:
    """summary.json, the result tables (CSV), report.html (and report.pdf) in ``output_dir``,
    all or nothing; returns the summary document."""
    from .pipeline import write_outputs as write

    return write(result, output_dir, pdf=pdf)


def plan_sweep(case: Case | str | os.PathLike) -> SweepPlan:
    """The points of the case's ``analyses.sweep`` (grid, Monte Carlo or SALib's sensitivity design), validated."""
    from .sweep import plan_sweep as plan

    return plan(_case(case))


def run_sweep(case: Case | str | os.PathLike | SweepPlan, output_dir: str | os.PathLike, *, scheduler: str | None = None,
          workers: int | None = None, resume: bool = False, retries: int = 3, progress: Callable[[str], None] | None = None,
          client=None) -> SweepResult:
    """Run the case's sweep on Dask (a LocalCluster, or ``scheduler`` ``tcp://HOST:PORT``) into
    ``output_dir/sweep.parquet``; ``resume`` runs only the points missing there."""
    from pathlib import Path

    from .sweep import SweepPlan
    from .sweep import plan_sweep as plan
    from .sweep import run_sweep as run

    chosen = case if isinstance(case, SweepPlan) else plan(_case(case))
    return run(chosen, Path(output_dir), scheduler=scheduler, workers=workers, resume=resume, retries=retries,
                     progress=progress, client=client)
