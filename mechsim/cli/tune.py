"""``mechsim tune``: tune the cascade controller of a case (SICOMAT's frequency or time approach)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..errors import EXIT_CHECK_FAILED

from .options import case_argument, json_option, progress


@click.command(epilog="""\b
Examples:
  mechsim tune cases/sicomat_5m4s_axis.yaml
  mechsim tune cases/sicomat_5m4s_axis.yaml --json
  mechsim tune cases/sicomat_5m4s_axis.yaml --method time
  mechsim tune cases/sicomat_5m4s_axis.yaml -o output/axis_tuned.yaml
The requirements (c_speed, c_position, phase and gain margins, overshoots) come from the case's
analyses.tune section, defaults otherwise (c 4 and 16, 45 deg, 60 deg, 6 dB). When they conflict,
the best compromise is printed (and written with -o) and the command exits 1.
""")
@case_argument
@click.option("--method", type=click.Choice(["frequency", "time"]), default=None,
              help="Frequency approach (default) or time approach; overrides the case.")
@json_option
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the case with the tuned gains filled in (comments and layout kept).")
def tune(case: str, method: str | None, as_json: bool, output: Path | None) -> None:
    """Tune the speed (PI/IP) and position (P) loops of CASE; print initial and final gains with
    the margins and bandwidths they achieve on the complete sampled model."""
    from .. import api
    from ..io.results import dumps

    loaded = api.load_case(case)
    progress(f"{loaded.name}: tuning ({method or (loaded.analyses.tune.method if loaded.analyses.tune else 'frequency')} approach)")
    result = api.tune(loaded, method=method)
    if output is not None:
        write_tuned(loaded, result, output)
    if as_json:
        click.echo(dumps({"case": loaded.name, **result.to_dict()}), nl=False)
    else:
        click.echo(format_tuning(loaded.name, result))
    if not result.feasible:  # the best compromise is printed (and written); the requirements it misses fail the command
        for failure in result.unmet:
            click.echo(f"{loaded.name}: tuning requirement not met: {failure}", err=True)
        sys.exit(EXIT_CHECK_FAILED)


def write_tuned(case, result, output: Path) -> None:
    from ..case.edit import set_values
    from ..io.results import write_text_atomic

    gains = result.optimised.gains
    values = {"control.speed.kp": gains.kp}
    if gains.ti is not None:
        values["control.speed.ti"] = gains.ti
    if gains.kv is not None:
        values["control.position.gain"] = gains.kv
    text = case.path.read_text(encoding="utf-8")
    write_text_atomic(output, set_values(text, case, values))


def _row(label, tuning):
    s, p = tuning.speed, tuning.position
    def num(x, fmt):
        return "-" if x is None else format(x, fmt)
    return (f"{label:<10} kp {num(tuning.gains.kp, '.5g'):>10}  ti {num(tuning.gains.ti, '.5g'):>10} s  kv {num(tuning.gains.kv, '.5g'):>9} 1/s | "
            f"speed PM {num(s.phase_margin_deg, '.2f'):>6} deg at {num(s.crossover_rad_s, '.4g'):>7} rad/s, GM {num(s.gain_margin_db, '.2f'):>6} dB | "
            f"position PM {num((p.phase_margin_deg if p is not None else None), '.2f'):>6} deg at {num((p.crossover_rad_s if p is not None else None), '.4g'):>7} rad/s, GM {num((p.gain_margin_db if p is not None else None), '.2f'):>6} dB")


def format_tuning(name: str, result) -> str:
    lines = [f"{name}: {result.method} approach, {result.iterations} evaluations"]
    for note in result.notes:
        lines.append(f"  {note}")
    if result.initial is not None:
        lines.append("  " + _row("initial", result.initial))
    lines.append("  " + _row("tuned", result.optimised))
    return "\n".join(lines)
