"""``mechsim reduce``: a reduced model of a case, with its measured error."""

from __future__ import annotations

from pathlib import Path

import click

from .options import case_argument, json_option


@click.command(epilog="""\b
Examples:
  mechsim reduce cases/sicomat_5m4s.yaml --method balanced --order 6
  mechsim reduce cases/sicomat_5m4s.yaml --method balanced-dc --tol 1e-4 --json
  mechsim reduce cases/sicomat_5m4s.yaml --method modal --fmax 200
  mechsim reduce cases/sicomat_5m4s.yaml --method lumping --fmax 200 -o output/5m4s_lumped.yaml
  mechsim reduce cases/sicomat_5m4s.yaml --method lumping --merge structure,secondary
  mechsim reduce cases/cdplayer.yaml --method balanced --order 10 -o output/cdplayer_10.npz
""")
@case_argument
@click.option("--method", type=click.Choice(["balanced", "balanced-dc", "modal", "lumping"]), required=True,
              help="balanced truncation, singular perturbation (DC matched), eigenmode truncation, physical lumping.")
@click.option("--order", type=click.IntRange(min=1), default=None, help="Reduced order (states; modal: modes).")
@click.option("--tol", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Balanced: keep Hankel singular values above TOL times the largest.")
@click.option("--fmax", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Modal: keep modes up to FMAX Hz; lumping: merge couplings stiffer than FMAX Hz.")
@click.option("--merge", "merge", multiple=True, help="Lumping: a comma-separated group of bodies to merge (repeatable).")
@json_option
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the reduced model: .npz (A, B, C, D and names) or, for lumping, a .yaml case.")
def reduce(case: str, method: str, order, tol, fmax, merge, as_json: bool, output: Path | None) -> None:
    """Reduce CASE's model and report the error: Hankel singular values and the a-priori bound
    (balanced), the H-infinity error (absolute and relative) and the static gain error.

    Rigid-body (marginal) modes are split off and kept exactly; errors refer to the stable part.
    """
    from .. import api
    from ..io.results import dumps

    chosen = [name for name, value in (("--order", order), ("--tol", tol), ("--fmax", fmax), ("--merge", merge)) if value]
    if len(chosen) != 1:
        raise click.UsageError("give exactly one of --order, --tol, --fmax or --merge")
    if output is not None and output.suffix.lower() not in (".npz", ".yaml", ".yml"):
        raise click.BadParameter("write .npz, or .yaml for a lumped case", param_hint="-o")
    if output is not None and output.suffix.lower() in (".yaml", ".yml") and method != "lumping":
        raise click.BadParameter("a .yaml output is a lumped case file: only --method lumping makes one", param_hint="-o")
    groups = tuple(tuple(name.strip() for name in group.split(",") if name.strip()) for group in merge) or None
    loaded = api.load_case(case)
    result = api.reduce(loaded, method=method, order=order, tol=tol, fmax=fmax, merge=groups, responses=False)
    if output is not None:
        write_reduced(result, output, loaded)
    if as_json:
        click.echo(dumps({"case": loaded.name, **result.to_dict()}), nl=False)
        return
    click.echo(format_result(loaded.name, result))


def write_reduced(result, output: Path, case) -> None:
    import io

    import numpy as np

    from ..io.results import write_text_atomic

    if output.suffix.lower() in (".yaml", ".yml"):
        from ..reduction.lumping import case_yaml

        text = case_yaml(result.lumped_case, name=f"{case.name}_lumped",
                         description=f"Lumped from {case.name} by mechsim ({result.label}):\n" + "\n".join(result.notes))
        write_text_atomic(output, text)
        return
    model = result.reduced
    buffer = io.BytesIO()
    np.savez(buffer, A=model.a, B=model.b, C=model.c, D=model.d, state_names=np.array(model.state_names),
             input_names=np.array(model.input_names), output_names=np.array(model.output_names))
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.name}.tmp")
    tmp.write_bytes(buffer.getvalue())
    tmp.replace(output)


def format_result(name: str, r) -> str:
    lines = [f"{name}: {r.label}: order {r.full_order} -> {r.order}"
             + (f" ({r.kept_marginal_states} marginal state(s) kept exactly)" if r.kept_marginal_states else "")]
    if r.hankel_singular_values is not None:
        shown = ", ".join(f"{v:.4g}" for v in r.hankel_singular_values[:12])
        more = " ..." if len(r.hankel_singular_values) > 12 else ""
        lines.append(f"  Hankel singular values (stable part): {shown}{more}; kept {r.cut}")
        lines.append(f"  bounds: {r.lower_bound:.4g} <= ||G - Gr||inf <= 2 * tail = {r.error_bound:.4g}"
                     + (f"; numerically minimal order {r.minimal_order}" if r.minimal_order is not None else ""))
    lines.append(f"  H-infinity error {r.hinf_error:.4g} (relative {r.hinf_error_relative:.3g}) at {r.hinf_error_frequency_hz:.4g} Hz")
    lines.append(f"  static gain error {r.dc_gain_error:.4g}")
    for mode in r.kept_modes:
        lines.append(f"  kept mode {mode.get('mode', '')}: {mode['frequency_hz']:.6g} Hz" + (" (rigid body)" if mode.get("rigid_body") else ""))
    if r.mode_comparison:
        lines.append(f"  {'mode':>4}  {'full [Hz]':>12}  {'lumped [Hz]':>12}  {'difference':>10}")
        for m in r.mode_comparison:
            lumped = "lost" if m["lumped_hz"] is None else f"{m['lumped_hz']:.6g}"
            diff = "" if m["relative_difference"] is None else f"{100 * m['relative_difference']:+.3f} %"
            lines.append(f"  {m['mode']:>4}  {m['full_hz']:>12.6g}  {lumped:>12}  {diff:>10}")
    for note in r.notes:
        lines.append(f"  note: {note}")
    for warning in r.warnings:
        lines.append(f"  WARNING: {warning}")
    return "\n".join(lines)
