"""``mechsim modal``: natural frequencies, damping and mode participation of a case."""

from __future__ import annotations

import click

from .options import case_argument, json_option


@click.command(epilog="""\b
Examples:
  mechsim modal cases/sicomat_5m4s.yaml
  mechsim modal cases/sicomat_5m4s.yaml --modes 3 --json
  mechsim modal cases/sicomat_2ms.yaml --csv output/2ms_modes.csv
""")
@case_argument
@click.option("--modes", type=click.IntRange(min=1), default=None,
              help="Number of lowest modes (default: the case's analyses.modal.modes, else all up to 300 DOF).")
@click.option("--undamped-only", is_flag=True, help="Skip the damped eigenproblem.")
@json_option
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False, writable=True), default=None,
              help="Also write the mode table (frequencies, damping, participation) as CSV.")
def modal(case: str, modes: int | None, undamped_only: bool, as_json: bool, csv_path: str | None) -> None:
    """Modal analysis of CASE: undamped modes (K phi = w^2 M phi), damping ratios, participation.

    The table lists each mode's frequency in Hz, its damping ratio and the degrees of freedom that
    carry most of its kinetic energy. Rigid-body modes are marked as such.
    """
    from .. import api
    from ..io.results import csv_text, dumps, write_text_atomic

    loaded = api.load_case(case)
    result = api.modal_analysis(loaded, modes=modes, damped=False if undamped_only else None)
    if csv_path:
        write_text_atomic(csv_path, csv_text(result.to_pandas()))
    if as_json:
        document = {"case": loaded.name, **result.to_dict()}
        click.echo(dumps(document), nl=False)
        return
    click.echo(format_table(loaded.name, result))


def _share(fraction: float) -> str:
    """A kinetic-energy share in percent with two significant digits (a 301-mass rigid mode: 0.33 %, not 0 %)."""
    percent = 100 * fraction
    return f"{percent:.0f} %" if percent >= 10 else f"{percent:.2g} %"


def format_table(name: str, result) -> str:
    lines = [f"Modes of {name} ({len(result.dof_names)} degrees of freedom; {result.undamped_method})"]
    header = (f"{'mode':>4}  {'undamped [Hz]':>13}  {'natural |s|/2pi':>15}  {'damped Im(s)/2pi':>16}  {'damping ratio':>13}  "
              "dominant degrees of freedom (kinetic energy share)")
    lines += [header, "-" * len(header)]

    def number(value, digits: int = 6) -> str:
        return "-" if value is None else f"{value:.{digits}g}"

    for m in result.modes:
        freq = "rigid body" if m.rigid_body else f"{m.frequency_hz:.6g}"
        zeta = "-" if m.damping_ratio is None else ("0" if m.damping_ratio == 0 else f"{m.damping_ratio:.4g}")
        shares = ", ".join(f"{d} {_share(m.participation[result.dof_names.index(d)])}" for d in m.dominant(result.dof_names))
        lines.append(f"{m.number:>4}  {freq:>13}  {number(m.natural_frequency_hz):>15}  {number(m.damped_frequency_hz):>16}  "
                     f"{zeta:>13}  {shares}")
    lines.append("undamped: from K phi = w^2 M phi; natural: |s|/2pi of the damped eigenvalue s (undamped-equivalent); "
                 "damped: |Im s|/2pi, the frequency of the free damped vibration")
    if result.damped_method:
        lines.append(f"damping from: {result.damped_method}")
    return "\n".join(lines)
