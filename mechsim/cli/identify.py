"""``mechsim identify``: physical parameters of a case's model from its measured data."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .options import case_argument, json_option, progress

METHOD_NAMES = {"idim-ls": "IDIM-LS", "output-error": "output error (DIDIM)", "frf": "FRF fit"}


@click.command(epilog="""\b
Examples:
  mechsim identify cases/emps_identify.yaml
  mechsim identify cases/emps_identify.yaml --method output-error
  mechsim identify cases/emps_identify.yaml --json | python -m json.tool
  mechsim identify cases/emps_identify.yaml -o output/emps_identified.yaml
  mechsim identify cases/sicomat_5m4s_frf_synthetic.yaml
The unknowns (case paths such as model.bodies[load].mass), their bounds, the signals and the
processing come from the case's analyses.identify section; --method overrides its method.
""")
@case_argument
@click.option("--method", type=click.Choice(["idim-ls", "output-error", "frf"]), default=None,
              help="IDIM-LS (inverse model, least squares), output error (closed-loop simulation fitted to the "
                   "measurement, from the IDIM-LS estimates) or FRF fit; overrides the case.")
@json_option
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the case with the identified values filled in (comments and layout kept).")
def identify(case: str, method: str | None, as_json: bool, output: Path | None) -> None:
    """Estimate the unknown parameters of CASE from its measurement; print each with its standard
    deviation, the condition number, and the relative error on the estimation and validation records.

    --json prints {case, method, parameters: {PATH: {value, std, relative_std_percent, unit}},
    condition_number, relative_error, validation: {relative_error}}, values in SI, errors as
    fractions.
    """
    from .. import api
    from ..io.results import dumps

    loaded = api.load_case(case)
    spec = loaded.analyses.identify
    chosen = method or (spec.method if spec is not None else "idim-ls")
    progress(f"{loaded.name}: identifying ({METHOD_NAMES[chosen]})")
    result = api.identify(loaded, method=method)
    if output is not None:
        write_identified(loaded, result, output)
        progress(f"wrote {output}")
    if as_json:
        click.echo(dumps(result.json_document(loaded.name)), nl=False)
        return
    click.echo(format_identification(loaded.name, result))


def write_identified(case, result, output: Path) -> None:
    """The case file with the identified values at their paths, data files still found from the
    new location; checked to load before it is written."""
    from ..case import case_from_text
    from ..case.edit import relocated, set_values
    from ..identification import identified_values
    from ..io.results import write_text_atomic

    if case.path is None:
        raise click.UsageError("-o needs a case read from a file")
    values = identified_values(result, case, case.analyses.identify)
    text = set_values(case.path.read_text(encoding="utf-8"), case, values, digits=17)  # exact: a quantized loop feels 1e-10
    output.parent.mkdir(parents=True, exist_ok=True)  # (relative data paths are checked through it)
    text = relocated(text, case, output.parent)
    case_from_text(text, str(output), path=output.resolve())
    write_text_atomic(output, text)


def _number(value: float, digits: int = 6) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def _correlation(value: float) -> str:
    text = f"{value:6.2f}" if math.isfinite(value) else "     -"
    return "  0.00" if text == " -0.00" else text


def format_identification(name: str, result) -> str:
    """A plain-text table of the estimates and the fit metrics."""
    width = max(len(p.path) for p in result.parameters)
    lines = [f"{name}: {METHOD_NAMES[result.method]}, {result.samples} equations, "
             f"condition number {_number(result.condition_number, 4)}"]
    lines.append(f"  {'parameter':<{width}}  {'value':>12}  {'std':>10}  {'rel. std':>9}  unit")
    for p in result.parameters:
        lines.append(f"  {p.path:<{width}}  {_number(p.value, 7):>12}  {_number(p.std, 4):>10}  "
                     f"{_number(p.relative_std_percent, 3) + ' %':>9}  {p.unit}")
    fit = result.estimation
    line = f"  relative error: estimation {_number(100 * fit.relative_error, 4)} %"
    if fit.initial_relative_error is not None:
        line += f" (start values {_number(100 * fit.initial_relative_error, 4)} %)"
    if result.validation is not None:
        line += f", validation {_number(100 * result.validation.relative_error, 4)} %"
        if result.validation.initial_relative_error is not None:
            line += f" (start values {_number(100 * result.validation.initial_relative_error, 4)} %)"
    lines.append(line)
    if result.method == "idim-ls":  # the norm of the unweighted equations; sigma of the weighted ones (1 when weighted)
        unit = f" {fit.units[0]}" if len(set(fit.units)) == 1 else ""
        sigma_unit = "" if result.options.get("weighting") == "weighted" else unit
        lines.append(f"  residual norm: {_number(result.residual_norm, 5)}{unit}, standard deviation "
                     f"{_number(result.residual_std, 4)}{sigma_unit}")
    else:
        how = "each signal over its measured norm" if result.method == "output-error" else "weighted by 1/std(H1)"
        lines.append(f"  residual norm ({how}, dimensionless): {_number(result.residual_norm, 5)}, standard deviation "
                     f"{_number(result.residual_std, 4)}")
    if len(result.parameters) > 1:
        lines.append("  correlation of the estimates (rows and columns in the table's order):")
        for row in result.correlation:
            lines.append("    " + " ".join(_correlation(value) for value in row))
    for mode in result.modes:
        measured = f"{mode['measured_hz']:.5g} Hz measured" if mode.get("measured_hz") is not None else "no measured peak"
        lines.append(f"  mode {mode['number']}: {mode['frequency_hz']:.5g} Hz, damping {_number(mode['damping_ratio'], 3)} "
                     f"({measured})")
    for note in result.notes:
        lines.append(f"  note: {note}")
    return "\n".join(lines)
