"""Render a case's results to a self-contained HTML report (Jinja2, autoescape, StrictUndefined).

Figures are embedded as inline SVG and the CSS is inlined, so the file opens offline and can be
mailed as is. With ``SOURCE_DATE_EPOCH`` set the date is taken from it, so two runs give
byte-identical reports.
"""

from __future__ import annotations

import datetime as _dt
import os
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

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        autoescape=jinja2.select_autoescape(["html", "j2"], default_for_string=True),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
    )
    env.filters["num"] = format_number
    return env


def _css() -> str:
    """The report stylesheet, inlined into every page (self-contained HTML)."""
    return (templates_dir() / "report.css").read_text(encoding="utf-8")


def format_number(value, digits: int = 5) -> str:
    """Engineering number formatting for tables: 5 significant digits, '-' for missing."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int,)) and not isinstance(value, bool):
        return str(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if number != number:
        return "–"
    if number == 0:
        return "0"
    magnitude = abs(number)
    if 1e-3 <= magnitude < 1e6:
        return f"{number:.{digits}g}"
    return f"{number:.{digits - 1}e}"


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


def render_html(case_result, figures: dict[str, str]) -> str:
    """HTML text of the report for one :class:`~mechsim.pipeline.CaseResult`."""
    from .. import __version__

    case = case_result.case
    template = _environment().get_template("report.html.j2")
    modal = case_result.results.get("modal")
    return template.render(
        css=_css(),
        case=case,
        version=__version__,
        date=report_date(),
        created=report_moment().isoformat(),
        # timings differ from run to run: a reproducible report leaves them out
        reproducible=bool(os.environ.get("SOURCE_DATE_EPOCH")),
        parameters=parameter_rows(case),
        modal=modal,
        simulation=case_result.results.get("simulate"),
        reductions=case_result.results.get("reduce"),
        frequency=case_result.results.get("frequency"),
        tuning=case_result.results.get("tune"),
        torque_speed=case_result.results.get("torque_speed"),
        comparison=case_result.results.get("compare"),
        measurement=case.spec.measurement,
        figures=figures,
        wall_times=case_result.wall_times,
        kinematics=case_result.results.get("kinematics"),
        failed=case_result.failed,
    )


def build_figures(case_result) -> dict[str, str]:
    """Every figure the report shows, as inline SVG strings keyed by name."""
    from . import figures as fig

    out: dict[str, str] = {}
    modal = case_result.results.get("modal")
    if modal is not None and len(modal.modes) > 0:
        out["mode_shapes"] = fig.to_svg(fig.mode_shapes(modal))
    simulation = case_result.results.get("simulate")
    if simulation is not None:
        runs = list(simulation.runs.values())
        # multibody runs have their own figures (templates/multibody.html.j2); the others the time histories
        multibody = {run.name: fig.multibody_figures(run) for run in runs}
        for run_name, figures in multibody.items():
            for key, figure in figures.items():
                out[f"multibody_{run_name}_{key}"] = fig.to_svg(figure)
        if not any(multibody.values()):
            out["time_histories"] = fig.to_svg(fig.time_histories(runs, fig.simulation_panels(runs[0])))
    curves = case_result.results.get("torque_speed")
    if curves is not None:
        out["torque_speed"] = fig.to_svg(fig.torque_speed_curves(curves))
    frequency = case_result.results.get("frequency")
    if frequency is not None:
        loops = {f"{name} loop": analysis for name, analysis in frequency.loops.items()}
        out["frequency_bode"] = fig.to_svg(fig.loop_bode(loops))
        out["frequency_nichols"] = fig.to_svg(fig.nichols(loops))
        out["frequency_steps"] = fig.to_svg(fig.loop_steps(loops))
    tuning = case_result.results.get("tune")
    if tuning is not None:
        loops = {}
        for label, part in (("initial", tuning.initial), ("tuned", tuning.optimised)):
            if part is not None:
                for name, analysis in part.loops.items():
                    loops[f"{label} {name}"] = analysis
        out["tune_bode"] = fig.to_svg(fig.loop_bode(loops))
        out["tune_nichols"] = fig.to_svg(fig.nichols(loops))
        out["tune_steps"] = fig.to_svg(fig.loop_steps(loops))
    comparison = case_result.results.get("compare")
    if comparison is not None:
        for name, signal in comparison.signals.items():
            out[f"compare_{name}"] = fig.to_svg(fig.comparison_signal(comparison, signal))
            if signal.tube_lower is not None:
                out[f"tube_{name}"] = fig.to_svg(fig.tube_plot(signal))
    reductions = case_result.results.get("reduce")
    if reductions is not None:
        for index, result in enumerate(reductions.results):
            if result.hankel_singular_values is not None and len(result.hankel_singular_values):
                out[f"reduce{index}_hsv"] = fig.to_svg(fig.hankel_values(result))
            if result.responses is not None:
                out[f"reduce{index}_bode"] = fig.to_svg(fig.bode_comparison(result))
                if "time" in result.responses:
                    out[f"reduce{index}_step"] = fig.to_svg(fig.step_comparison(result))
    return out


def render_pdf(html: str) -> bytes:
    """The same report as PDF (WeasyPrint: print CSS, page numbers, table of contents with page
    numbers, bookmarks). With SOURCE_DATE_EPOCH set the bytes are reproducible: the creation date
    comes from the HTML and fontTools stamps subset fonts with that epoch."""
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
        return weasyprint.HTML(string=html, base_url=str(templates_dir())).write_pdf()
    except Exception as exc:  # a rendering failure is a report failure, not a crash
        raise ReportError(f"PDF rendering failed ({type(exc).__name__}): {exc}") from None


def render_index(batch, junit_name: str | None = None) -> str:
    """HTML table of a batch of cases: status, key metrics, links to each report."""
    from .. import __version__

    return _environment().get_template("index.html.j2").render(css=_css(), batch=batch, version=__version__, date=report_date(), junit=junit_name)
