"""Render a case's results to a self-contained HTML report (Jinja2, autoescape, StrictUndefined).

Figures are embedded as inline SVG and the CSS is inlined, so the file opens offline and can be
mailed as is. With ``SOURCE_DATE_EPOCH`` set the date is taken from it, so two runs give
byte-identical reports.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import re
import sys
from pathlib import Path

from ..errors import ReportError
from ..units import DISPLAY_UNITS

PACKAGE_ROOT = Path(__file__).resolve().parent.parent


def templates_dir() -> Path:
    """Where the report templates are: $MECHSIM_TEMPLATES, the source tree, or the installed share folder."""
    candidates = []
    if os.environ.get("MECHSIM_TEMPLATES"):
        candidates.append(Path(os.environ["MECHSIM_TEMPLATES"]))
    candidates.append(PACKAGE_ROOT.parent / "templates")
    candidates.append(Path(sys.prefix) / "share" / "mechsim" / "templates")
    for candidate in candidates:
        if (candidate / "report.html.j2").is_file():
            return candidate
    raise ReportError("report templates not found (looked in: " + ", ".join(map(str, candidates)) + ")")


def report_moment() -> _dt.datetime:
    """Now, or SOURCE_DATE_EPOCH when set (reproducible reports)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        try:
            moment = _dt.datetime.fromtimestamp(int(epoch), tz=_dt.timezone.utc)
        except ValueError:
            raise ReportError(f"SOURCE_DATE_EPOCH must be an integer, got {epoch!r}") from None
    else:
        moment = _dt.datetime.now(tz=_dt.timezone.utc)
    return moment.replace(microsecond=0)


def report_date() -> str:
    return report_moment().strftime("%Y-%m-%d %H:%M UTC")


def _environment():
    import jinja2

    from . import formats

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        autoescape=jinja2.select_autoescape(["html", "j2"], default_for_string=True),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
    )
    env.filters.update(formats.FILTERS)
    return env


def _css() -> str:
    """The report stylesheet, inlined into every page (self-contained HTML)."""
    return (templates_dir() / "report.css").read_text(encoding="utf-8")


def format_number(value, digits: int = 5) -> str:
    """Plain numbers in tables: ``digits`` significant digits, '–' for missing (see formats)."""
    from . import formats

    return formats.num(value, digits)


def parameter_rows(case) -> list[dict]:
    """The model's parameters as (element, parameter, value, unit) rows, straight from the case."""
    from ..case.topology import coupling_kind

    model = case.model
    rows: list[dict] = []
    if getattr(model, "type", None) != "lumped":
        return rows
    kinds = {b.name: ("linear" if b.mass is not None else "torsional") for b in model.bodies}
    for b in model.bodies:
        if b.mass is not None:
            rows.append({"element": f"body {b.name}", "parameter": "mass", "value": b.mass, "unit": "kg"})
        else:
            rows.append({"element": f"body {b.name}", "parameter": "inertia", "value": b.inertia, "unit": DISPLAY_UNITS["inertia"]})
    for c in model.couplings:
        kind = coupling_kind(c, kinds)
        name = c.name or f"k_{c.between[0]}_{c.between[1]}"
        element = f"coupling {name} ({c.between[0]}–{c.between[1]})"
        stiff, damp = ("linear_stiffness", "linear_damping") if kind == "linear" else ("torsional_stiffness", "torsional_damping")
        rows.append({"element": element, "parameter": "stiffness", "value": c.stiffness, "unit": DISPLAY_UNITS[stiff]})
        rows.append({"element": element, "parameter": "damping", "value": c.damping, "unit": DISPLAY_UNITS[damp]})
        if c.ratio != (1.0, 1.0):
            rows.append({"element": element, "parameter": "ratio", "value": f"{format_number(c.ratio[0])}, {format_number(c.ratio[1])}", "unit": "SI"})
        if c.backlash:
            rows.append({"element": element, "parameter": "backlash", "value": c.backlash, "unit": "m" if kind == "linear" else "rad"})
    for t in model.transmissions:
        element = f"transmission {t.name or t.driver + '_' + t.driven} ({t.driver}→{t.driven})"
        for key, unit in (("gear_ratio", "-"), ("radius", "m"), ("pitch", "m"), ("factor", "SI")):
            if getattr(t, key) is not None:
                rows.append({"element": element, "parameter": key.replace("_", " "), "value": getattr(t, key), "unit": unit})
    for f in model.friction:
        where = f.body if f.body is not None else "–".join(f.between)
        body = f.body if f.body is not None else next((b for b in f.between if b != "ground"), f.between[0])
        linear = kinds.get(body) == "linear"
        if f.viscous:
            rows.append({"element": f"friction {where}", "parameter": "viscous", "value": f.viscous, "unit": "N*s/m" if linear else "N*m*s/rad"})
        if f.coulomb:
            rows.append({"element": f"friction {where}", "parameter": "coulomb", "value": f.coulomb, "unit": "N" if linear else "N*m"})
    return rows


def gain_units(case, frequency=None, tuning=None) -> dict[str, str]:
    """Units of the cascade gains for table heads, from the loops' measured units and the unit
    of the speed controller's output (the current set-point when there is a current loop).

    kp: speed-controller output per speed unit; ti: s; kv: speed set-point per position unit
    ("1/s" when speed is position per second, "(rad/s)/m" for a motor speed over a linear scale).
    """
    loops = {}
    for source in (frequency.loops if frequency is not None else {},
                   tuning.optimised.loops if tuning is not None else {}):
        loops.update({name: analysis for name, analysis in source.items() if name not in loops})
    speed = loops["speed"].unit if "speed" in loops else None
    position = loops["position"].unit if "position" in loops else None
    output = None
    control, actuator = case.spec.control, case.spec.actuator
    if control is not None and control.current is not None:
        output = "A"
    elif actuator is not None:
        from ..models.motor import actuator_model

        output = actuator_model(actuator).command_unit
    units = {"ti": "s"}
    units["kp"] = f"{output}/({speed})" if output and speed else "command/speed"
    if speed and position:
        units["kv"] = "1/s" if speed == f"{position}/s" else f"({speed})/{position}"
    else:
        units["kv"] = "speed/position"
    return units


_TARGETS = {
    "speed_crossover_rad_s": ("speed-loop crossover", "hz_from_rad_s"),
    "position_crossover_rad_s": ("position-loop crossover", "hz_from_rad_s"),
    "speed_phase_margin_deg": ("speed-loop phase margin", "deg"),
    "position_phase_margin_deg_min": ("position-loop phase margin, at least", "deg"),
    "gain_margin_db_min": ("gain margin, at least", "db"),
    "speed_overshoot": ("speed-step overshoot", "percent"),
    "integral_overshoot": ("overshoot window of the integral action", "percent"),
    "position_overshoot": ("position-step overshoot", "percent"),
}


def target_text(targets) -> str:
    """The tuning targets as one sentence, each in its quantity's format and unit."""
    from . import formats as f

    def one(value, kind: str) -> str:
        if isinstance(value, (list, tuple)):
            return "–".join(one(v, kind).split(" ")[0] for v in value) + (" %" if kind == "percent" else "")
        if kind == "hz_from_rad_s":
            return f"{f.hz(f.rad_s_to_hz(value))} Hz"
        if kind == "deg":
            return f"{f.deg(value)} deg"
        if kind == "db":
            return f"{f.db(value)} dB"
        if kind == "percent":
            return f"{f.percent(value)} %"
        return f.num(value)

    parts = []
    for key, value in targets.to_dict().items():
        label, kind = _TARGETS.get(key, (key.replace("_", " "), "num"))
        parts.append(f"{label} {one(value, kind)}")
    return "; ".join(parts)


#: how each acceptance metric is shown: fractions in % (as the case file writes the limits),
#: fit already in %, RMSE and errors in the signal's unit
_CHECK_FORMATS = {"relative_error": "percent", "nrmse": "percent", "tube_outside_fraction": "percent",
                  "overlap_fraction": "percent",
                  "fit_percent": "percent_value", "correlation": "plain", "rmse": "unit", "max_abs_error": "unit"}


def check_rows(comparison) -> list[dict]:
    """The acceptance checks as table rows: value and limit in the metric's format and unit."""
    from . import formats as f

    rows = []
    for check in comparison.checks:
        # a signal's check, or one of the whole measurement (its coverage of the simulated span)
        unit = comparison.signals[check.signal].unit if check.signal in comparison.signals else ""
        kind = _CHECK_FORMATS.get(check.metric, "plain")

        def show(value, given: bool) -> str:
            # a measured value in its quantity's format (as in the metrics table); a limit as the
            # case file gives it, like the parameters (no trailing zeros)
            if kind == "percent":
                return f"{f.num(100 * value, 4) if given else f.percent(value, 4)} %"
            if kind == "percent_value":
                return f"{f.num(value, 4)} %"
            if kind == "unit":
                return f"{f.num(value, 4)} {unit}"
            return f.num(value, 6)

        rows.append({"signal": check.signal, "metric": check.metric.replace("_", " ").replace(" percent", ""),
                     "value": show(check.value, False), "limit": ("≤ " if check.upper else "≥ ") + show(check.limit, True),
                     "passed": check.passed})
    return rows


def summary_items(case_result) -> list[dict]:
    """The report's opening summary: per analysis, its key numbers as (label, text) rows and
    what it concluded -- every number read from the result objects, formatted by ``formats``."""
    from . import formats as f

    results = case_result.results
    items: list[dict] = []

    def item(anchor: str, title: str, rows: list[tuple[str, str]], conclusion: str = "") -> None:
        items.append({"anchor": anchor, "title": title, "rows": rows, "conclusion": conclusion})

    modal = results.get("modal")
    if modal is not None:
        flexible = [m for m in modal.modes if not m.rigid_body][:3]
        text = ", ".join(f"{f.hz(m.frequency_hz)} Hz" + (f" (damping {f.percent(m.damping_ratio)} %)" if m.damping_ratio is not None else "")
                         for m in flexible) or "none"
        rows = [("first flexible modes", text)]
        if modal.rigid_body_modes:
            rows.append(("rigid-body modes", str(modal.rigid_body_modes)))
        item("modal", "Modal analysis", rows, f"{f.plural(len(modal.modes), 'mode')} of a model with "
             f"{f.plural(len(modal.dof_names), 'degree of freedom', 'degrees of freedom')} ({modal.undamped_method}).")
    reductions = results.get("reduce")
    if reductions is not None:
        rows = [(r.label or r.method, f"{r.full_order} → {r.order} states, relative H∞ error {f.percent(r.hinf_error_relative)} %"
                 + (f" at {f.hz(r.hinf_error_frequency_hz)} Hz" if math.isfinite(r.hinf_error_frequency_hz) else ""))
                for r in reductions.results]
        front = reductions.trade_offs()
        conclusion = ""
        if front:
            conclusion = ("Best trade-offs (no other reduction has both fewer states and a smaller error): "
                          + "; ".join(f"{r.label or r.method} ({r.order} states, {f.percent(r.hinf_error_relative)} %)" for r in front) + ".")
        item("reduction", "Model reduction", rows, conclusion)
    frequency = results.get("frequency")
    if frequency is not None:
        rows = []
        for name, lp in frequency.loops.items():
            m = lp.margins
            rows.append((f"{name} loop", ("stable" if lp.stable else "UNSTABLE")
                         + f"; phase margin {f.deg(m.phase_margin_deg)} deg at {f.hz(f.rad_s_to_hz(m.crossover_rad_s))} Hz"
                         + f"; gain margin {f.db(m.gain_margin_db)} dB; bandwidth {f.hz(f.rad_s_to_hz(lp.bandwidth_rad_s))} Hz"))
        item("frequency", "Frequency analysis (the case's gains)", rows,
             "All loops are stable." if all(lp.stable for lp in frequency.loops.values()) else "A loop is unstable.")
    tuning = results.get("tune")
    if tuning is not None:
        units = gain_units(case_result.case, frequency, tuning)
        g = tuning.optimised.gains
        gains = [f"kp = {f.num(g.kp)} {units['kp']}"]
        if g.ti is not None:
            gains.append(f"ti = {f.seconds(g.ti)} s")
        if g.kv is not None:
            gains.append(f"kv = {f.num(g.kv)} {units['kv']}")
        rows = [("tuned gains", ", ".join(gains))]
        for loop, values in (("speed", tuning.optimised.speed), ("position", tuning.optimised.position)):
            if values is not None:
                rows.append((f"tuned {loop} loop", f"phase margin {f.deg(values.phase_margin_deg)} deg at "
                             f"{f.hz(f.rad_s_to_hz(values.crossover_rad_s))} Hz; gain margin {f.db(values.gain_margin_db)} dB; "
                             f"step overshoot {f.overshoot(values.overshoot_percent)} %"))
        item("tuning", f"Controller tuning ({tuning.method} approach)", rows, f"{tuning.iterations} evaluations of the full-model loops.")
    simulation = results.get("simulate")
    if simulation is not None:
        rows = []
        for run in simulation.runs.values():
            errors = [s for name, s in run.signals.items() if name.endswith("_error")]
            text = f"{f.seconds(run.simulated_time_s)} s simulated, {run.method}"
            for s in errors:
                text += f"; {s.name.replace('_', ' ')}: largest {f.num(s.peak, 4)} {s.unit}, RMS {f.num(s.rms, 4)} {s.unit}"
            rows.append((run.name, text))
        item("simulation", "Simulation", rows)
    curves = results.get("torque_speed")
    if curves is not None:
        item("torque-speed", "Torque-speed characteristic",
             [("supply voltages", ", ".join(f"{f.num(v)} V" for v in curves.voltages)),
              ("motor models", ", ".join(m.replace("_", " ") for m in curves.speed_by_model))])
    contact = results.get("contact_geometry")
    if contact is not None:
        rows = []
        for name, r in contact.entries.items():
            text = (f"tan γe {f.num(r.tan_gamma_e_3mm, 4)} at 3 mm amplitude, Klingel wavelength "
                    f"{f.num(r.wavelength_3mm, 4)} m")
            if r.reference is not None and r.reference.inside is not None:
                outside = r.reference.outside_amplitudes
                text += (f"; inside the reference band at all {int(r.reference.evaluated.sum())} amplitudes compared"
                         if not outside.size else f"; OUTSIDE the reference band at {outside.size} of "
                         f"{int(r.reference.evaluated.sum())} amplitudes")
            rows.append((name, text))
        item("contact-geometry", "Wheel/rail contact geometry", rows)
    comparison = results.get("compare")
    if comparison is not None:
        rows = [(f"{s.name} [{s.unit}]", f"relative error {f.percent(s.metrics['relative_error'], 4)} %, RMSE {f.num(s.metrics['rmse'], 4)}, "
                 f"largest error {f.num(s.metrics['max_abs_error'], 4)}" + ("" if not s.checked else ("; passed" if s.passed else "; FAILED")))
                for s in comparison.signals.values()]
        failed = comparison.failures()
        conclusion = (f"All {len(comparison.checks)} acceptance checks passed." if comparison.checks and not failed else
                      f"{len(failed)} of {len(comparison.checks)} acceptance checks failed." if failed else "No acceptance limits given.")
        item("comparison", "Simulation against measurement", rows, conclusion)
    identification = results.get("identify")
    if identification is not None:
        from .identify_figures import summary_rows

        rows, conclusion = summary_rows(identification)
        item("identification", "Identification", rows, conclusion)
    return items


def render_html(case_result, figures: dict[str, str]) -> str:
    """HTML text of the report for one :class:`~mechsim.pipeline.CaseResult`."""
    from .. import __version__

    case = case_result.case
    template = _environment().get_template("report.html.j2")
    modal = case_result.results.get("modal")
    frequency = case_result.results.get("frequency")
    tuning = case_result.results.get("tune")
    comparison = case_result.results.get("compare")
    return template.render(
        css=_css(),
        case=case,
        version=__version__,
        date=report_date(),
        created=report_moment().isoformat(),
        # timings differ from run to run: a reproducible report leaves them out
        reproducible=bool(os.environ.get("SOURCE_DATE_EPOCH")),
        parameters=parameter_rows(case),
        summary=summary_items(case_result),
        checks=check_rows(comparison) if comparison is not None else (),
        modal=modal,
        simulation=case_result.results.get("simulate"),
        reductions=case_result.results.get("reduce"),
        frequency=frequency,
        tuning=tuning,
        gain_units=gain_units(case, frequency, tuning) if (frequency is not None or tuning is not None) else {},
        targets=target_text(tuning.targets) if tuning is not None and tuning.targets else "",
        torque_speed=case_result.results.get("torque_speed"),
        comparison=comparison,
        identification=case_result.results.get("identify"),
        measurement=case.spec.measurement,
        figures=figures,
        wall_times=case_result.wall_times,
        kinematics=case_result.results.get("kinematics"),
        contact_geometry=case_result.results.get("contact_geometry"),
        critical_speed=case_result.results.get("critical_speed"),
        curving=case_result.results.get("curving"),
        failed=case_result.failed,
        **sweep_context(case_result.results.get("sweep"), figures),
    )


#: rows of the failed-points table shown in the report (the sweep table has them all)
SWEEP_FAILED_ROWS = 50


def sweep_context(sweep, figures: dict) -> dict:
    """The template variables of the sweep section (none of it when there is no sweep)."""
    if sweep is None:
        return {"sweep": None}
    table = sweep.table
    parameters = [{"path": p, "unit": u, "distinct": int(table[p].nunique()), "least": float(table[p].min()),
                   "greatest": float(table[p].max())} for p, u in zip(sweep.plan.parameters, sweep.plan.units)]
    return {"sweep": sweep, "sweep_parameters": parameters, "sweep_table": sweep.table_path.name,
            "sweep_has_figures": any(name.startswith("sweep_") for name in figures),
            "sweep_failed_rows": SWEEP_FAILED_ROWS}


def write_sweep_report(sweep, path) -> None:
    """The report of a sweep (report.html): the base case and the sweep section, written atomically."""
    from ..io.results import write_text_atomic
    from ..pipeline import CaseResult

    result = CaseResult(case=sweep.plan.case, system=None, results={"sweep": sweep})
    write_text_atomic(path, render_html(result, build_figures(result)))


def build_figures(case_result) -> dict[str, list[str]]:
    """Every figure the report shows, as inline SVG strings: name -> the figures of that name
    (stacked quantities that would not fit one page are split into several)."""
    from . import figures as fig

    out: dict[str, list[str]] = {}

    def add(name: str, *figures) -> None:
        out.setdefault(name, []).extend(fig.to_svg(figure) for figure in figures)

    results = case_result.results
    critical = results.get("critical_speed")
    if critical is not None:
        from . import rail_figures

        add("rail_root_locus", rail_figures.root_locus(critical))
        add("rail_damping", rail_figures.damping_vs_speed(critical))
        if critical.nonlinear is not None and critical.nonlinear.runs:
            add("rail_bifurcation", rail_figures.bifurcation_points(critical))
    curving = results.get("curving")
    if curving is not None and curving.runs:
        from . import rail_figures

        add("rail_curving", rail_figures.curving_histories(curving))
    modal = results.get("modal")
    first_mode = None
    if modal is not None and len(modal.modes) > 0:
        add("mode_shapes", fig.mode_shapes(modal))
        flexible = [m for m in modal.modes if not m.rigid_body]
        first_mode = flexible[0].frequency_hz if flexible else None
    simulation = results.get("simulate")
    if simulation is not None:
        runs = list(simulation.runs.values())
        # multibody runs have their own figures (templates/multibody.html.j2); the others the time histories
        multibody = {run.name: fig.multibody_figures(run) for run in runs}
        for run_name, figures in multibody.items():
            for key, figure in figures.items():
                add(f"multibody_{run_name}_{key}", figure)
        if not any(multibody.values()):
            add("time_histories", *fig.time_histories(runs, fig.simulation_panels(runs[0])))
    kinematics = results.get("kinematics")
    if kinematics is not None and getattr(kinematics, "base_points", None) is not None:
        add("kinematics_poses", fig.kinematics_poses(kinematics))
    curves = results.get("torque_speed")
    if curves is not None:
        add("torque_speed", fig.torque_speed_curves(curves))
    frequency = results.get("frequency")
    if frequency is not None:
        loops = {f"{name} loop": analysis for name, analysis in frequency.loops.items()}
        for name in fig.loop_names(loops):
            add("frequency_bode", fig.loop_bode(loops, name, first_mode))
        add("frequency_nichols", fig.nichols(loops))
        add("frequency_steps", fig.loop_steps(loops))
    tuning = results.get("tune")
    if tuning is not None:
        loops = {}
        for label, part in (("initial", tuning.initial), ("tuned", tuning.optimised)):
            if part is not None:
                for name, analysis in part.loops.items():
                    loops[f"{label} {name}"] = analysis
        for name in fig.loop_names(loops):
            add("tune_bode", fig.loop_bode(loops, name, tuning.mechanical_frequency_hz or first_mode))
        add("tune_nichols", fig.nichols(loops))
        add("tune_steps", fig.loop_steps(loops))
    comparison = results.get("compare")
    if comparison is not None:
        for name, signal in comparison.signals.items():
            add(f"compare_{name}", fig.comparison_signal(comparison, signal))
            if signal.tube_lower is not None:
                add(f"tube_{name}", fig.tube_plot(signal))
    identification = results.get("identify")
    if identification is not None:
        from .identify_figures import identification_figures

        for name, figure in identification_figures(identification).items():
            add(name, figure)
    sweep = results.get("sweep")
    if sweep is not None:
        from .sweep_figures import sweep_figures

        for name, figure in sweep_figures(sweep).items():
            add(f"sweep_{name}", figure)
    contact = results.get("contact_geometry")
    if contact is not None:
        from .rail_contact_figures import contact_geometry_figures

        for entry, result in contact.entries.items():
            for name, figure in contact_geometry_figures(result).items():
                add(f"contact_{entry}_{name}", figure)
    reductions = results.get("reduce")
    if reductions is not None:
        # one figure of each kind for all reductions of the model: they share the full model, and
        # a reader compares them (an HSV, a Bode and a step figure per reduction were 40 axes
        # and half of `mechsim run` of the 5M4S case)
        balanced = [r for r in reductions.results if r.hankel_singular_values is not None and len(r.hankel_singular_values)]
        for group in _same_values(balanced):
            add("reduce_hsv", fig.hankel_values(group))
        with_responses = [r for r in reductions.results if r.responses is not None]
        if with_responses:
            chosen, _ = fig.pairs(with_responses[0].full)
            add("reduce_bode", fig.bode_comparison(with_responses, chosen))
            with_steps = [r for r in with_responses if "time" in r.responses]
            if with_steps:
                add("reduce_step", fig.step_comparison(with_steps, chosen))
    return out


def _same_values(results) -> list[list]:
    """Balanced reductions grouped by identical Hankel singular values (those of one full model)."""
    import numpy as np

    groups: list[list] = []
    for result in results:
        for group in groups:
            values = group[0].hankel_singular_values
            if values.shape == result.hankel_singular_values.shape and np.array_equal(values, result.hankel_singular_values):
                group.append(result)
                break
        else:
            groups.append([result])
    return groups


_INLINE_SVG = re.compile(r"<svg\b.*?</svg>", re.S)


def print_html(html: str) -> str:
    """The report's HTML for WeasyPrint: every inline SVG figure becomes an ``<img>`` of the same
    SVG (a data URL). WeasyPrint then draws it with its SVG renderer alone instead of running
    every element of the drawing through the HTML parser and the CSS cascade first: the 5M4S
    axis' PDF took 14 s of which 11 s went there (measured); the pixels are the same."""
    import base64

    def image(match: re.Match) -> str:
        data = base64.b64encode(match.group(0).encode("utf-8")).decode("ascii")
        return f'<img class="figure" alt="figure" src="data:image/svg+xml;base64,{data}">'

    return _INLINE_SVG.sub(image, html)


def layout_pdf(html: str):
    """The laid-out WeasyPrint document of a report (pages and their box trees); the PDF is
    ``layout_pdf(html).write_pdf()``, and the layout tests walk its boxes."""
    import warnings

    try:
        with warnings.catch_warnings():
            # WeasyPrint >= 70 warns at import when libharfbuzz-subset is missing and falls back to
            # fontTools for font subsetting -- the path whose output SOURCE_DATE_EPOCH makes
            # reproducible; the notice is for a future version, not a problem with this report
            warnings.filterwarnings("ignore", message="HarfBuzz-Subset will be required", category=DeprecationWarning)
            import weasyprint
    except ImportError:
        raise ReportError("the PDF report needs WeasyPrint: pip install weasyprint (or run with --no-pdf)") from None
    except OSError as exc:  # WeasyPrint loads Pango through cffi at import
        raise ReportError(f"WeasyPrint cannot load its system libraries ({exc}); install Pango "
                          "(Debian: apt install libpango-1.0-0 libpangoft2-1.0-0) or run with --no-pdf") from None
    import logging

    # WeasyPrint warns about every CSS property it ignores (e.g. screen-only rules); keep stderr for ours
    logging.getLogger("weasyprint").setLevel(logging.ERROR)
    logging.getLogger("fontTools").setLevel(logging.ERROR)
    try:
        return weasyprint.HTML(string=print_html(html), base_url=str(templates_dir())).render()
    except Exception as exc:  # a rendering failure is a report failure, not a crash
        raise ReportError(f"PDF rendering failed ({type(exc).__name__}): {exc}") from None


def render_pdf(html: str) -> bytes:
    """The same report as PDF (WeasyPrint: print CSS, page numbers, table of contents with page
    numbers, bookmarks). With SOURCE_DATE_EPOCH set the bytes are reproducible: the creation date
    comes from the HTML and fontTools stamps subset fonts with that epoch."""
    document = layout_pdf(html)
    try:
        return document.write_pdf()
    except Exception as exc:
        raise ReportError(f"PDF rendering failed ({type(exc).__name__}): {exc}") from None


def render_index(batch, junit_name: str | None = None) -> str:
    """HTML table of a batch of cases: status, key metrics, links to each report."""
    from .. import __version__

    return _environment().get_template("index.html.j2").render(css=_css(), batch=batch, version=__version__, date=report_date(), junit=junit_name)
