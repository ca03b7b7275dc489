"""``mechsim simulate``: time-domain simulation of a case's drive train, actuator and controller."""

from __future__ import annotations

from pathlib import Path

import click

from .options import case_argument, is_quiet, json_option


@click.command(epilog="""\b
Examples:
  mechsim simulate cases/emps.yaml
  mechsim simulate cases/sicomat_5m4s_axis.yaml -o output/axis.csv
  mechsim simulate cases/bldc_linear_actuator.yaml --json | python -m json.tool
  mechsim simulate cases/emps.yaml -o output/emps.parquet      (needs pyarrow)
With several runs in the case, -o FILE writes FILE_<run>.csv for each.
""")
@case_argument
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the signals (time + one column per signal, SI units) as .csv or .parquet.")
@click.option("--run", "only_run", default=None, help="Only the run with this name.")
@json_option
def simulate(case: str, output: Path | None, only_run: str | None, as_json: bool) -> None:
    """Simulate CASE as its analyses.simulate section says; print a summary of each run.

    The summary gives the simulated and wall-clock time (real-time factor), the solver used and
    the final value of the main signals. --json prints one document with, per run, the signal
    names and units, simulated_time_s, wall_time_s and steps.
    """
    from .. import api
    from ..errors import CaseError
    from ..io.results import dumps

    loaded = api.load_case(case)
    try:
        result = api.simulate(loaded, run=only_run, progress=_progress_bar())
    except CaseError as error:  # an unknown --run is a usage error of this command
        if only_run is not None and "no run named" in str(error):
            raise click.BadParameter(error.problems[0].message, param_hint="--run") from None
        raise
    if output is not None:
        write_signals(result, output)
    runs = list(result.runs.values())
    if as_json:
        document = {
            "case": loaded.name,
            "signals": [s.name for s in runs[0].signals.values()],
            "simulated_time_s": sum(r.simulated_time_s for r in runs),
            "wall_time_s": sum(r.wall_time_s for r in runs),
            "steps": sum(r.steps for r in runs),
            "runs": [r.to_dict() for r in runs],
        }
        click.echo(dumps(document), nl=False)
        return
    for r in runs:
        click.echo(f"{loaded.name} / {r.name}: {r.simulated_time_s:g} s simulated in {r.wall_time_s:.3g} s "
                   f"(real-time factor {r.real_time_factor:.0f}), {r.steps} steps, {r.events} events")
        click.echo(f"  solver: {r.method}")
        shown = [s for s in r.signals.values() if ":" not in s.name or s.name.startswith("x:")][:12]
        for s in shown:
            click.echo(f"  {s.name:<28} final {s.values[-1]: .6g} {s.unit}   max |.| {abs(s.values).max():.6g}")


def write_signals(result, output: Path) -> None:
    from ..errors import ReportError
    from ..io.results import csv_text, write_bytes_atomic, write_text_atomic

    suffix = output.suffix.lower()
    if suffix not in (".csv", ".parquet"):
        raise click.BadParameter("use a .csv or .parquet file name", param_hint="-o")
    runs = result.runs
    for name, run in runs.items():
        target = output if len(runs) == 1 else output.with_name(f"{output.stem}_{name}{output.suffix}")
        frame = run.to_pandas()
        if suffix == ".csv":
            write_text_atomic(target, csv_text(frame))
        else:
            try:
                import pyarrow  # noqa: F401
            except ImportError:
                raise ReportError("writing Parquet needs pyarrow: pip install pyarrow (or use -o FILE.csv)") from None
            import io

            buffer = io.BytesIO()
            frame.to_parquet(buffer)
            write_bytes_atomic(target, buffer.getvalue())


def _progress_bar():
    """Progress on stderr for long runs (the simulator only calls it after ~2 s)."""
    if is_quiet():
        return None
    import sys

    state = {"last": -1}

    def show(fraction: float) -> None:
        percent = int(100 * fraction)
        if sys.stderr.isatty():
            filled = percent // 4
            click.echo(f"\rmechsim: simulating [{'#' * filled}{' ' * (25 - filled)}] {percent:3d} %", err=True, nl=percent >= 100)
        elif percent // 10 > state["last"]:
            state["last"] = percent // 10
            click.echo(f"mechsim: simulating {percent} %", err=True)

    return show
