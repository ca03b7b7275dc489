"""``mechsim sweep``: the case's parameter study (``analyses.sweep``) on Dask workers."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .options import case_argument, json_option, progress


@click.command(epilog="""\b
Examples:
  mechsim sweep cases/sweep_5m4s_stiffness.yaml
  mechsim sweep cases/sweep_5m4s_stiffness.yaml -o output/stiffness --workers 2
  mechsim sweep cases/sweep_5m4s_stiffness.yaml --resume          # after an interruption
  mechsim sweep cases/robust_5m4s_axis.yaml --scheduler tcp://10.0.0.5:8786 --json
  mechsim sweep cases/sensitivity_5m4s_axis.yaml --workers 2    # Sobol indices (SALib) in summary.json
Writes DIR/sweep.parquet (one row per point: point, one column per parameter path [SI], one per
output, status, message, wall_time_s), DIR/chunks/ (the rows as they came, for --resume),
DIR/sweep.json, DIR/summary.json and DIR/report.html. Exit code (as mechsim batch, the most severe
point wins): 0 every point ok, 1 a point's analysis failed, 2 bad input (the sweep, or a point whose
case is invalid), 3 a point crashed or was lost with its worker more often than the retries allow.
""")
@case_argument
@click.option("-o", "--output", "output_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Output folder (default: output/<case name>-sweep/).")
@click.option("--scheduler", default="local", show_default=True,
              help="local (a LocalCluster on this machine) or a Dask scheduler's address, tcp://HOST:PORT.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="local: worker processes (default: the CPU count, at most 4); a scheduler: wait for this many.")
@click.option("--resume", is_flag=True, help="Keep the points an interrupted run of this sweep wrote to DIR; run the others.")
@click.option("--retries", type=click.IntRange(min=0), default=3, show_default=True,
              help="Times a point is submitted again when its worker is lost.")
@click.option("--report/--no-report", default=True, show_default=True, help="Write DIR/report.html.")
@json_option
def sweep(case: str, output_dir: Path | None, scheduler: str, workers: int | None, resume: bool, retries: int,
          report: bool, as_json: bool) -> None:
    """Run the parameter study of CASE: every point of analyses.sweep, one table row each."""
    import json

    from .. import api
    from ..io.results import dumps, write_text_atomic

    loaded = api.load_case(case)
    plan = api.plan_sweep(loaded)
    target = output_dir or Path("output") / f"{loaded.name}-sweep"
    from .batch import probe_output

    probe_output(target / "sweep.parquet")
    progress(f"sweep: {loaded.name}: {len(plan.points)} point(s) ({plan.kind}) of {', '.join(plan.analyses)} -> {target}/")
    result = api.run_sweep(plan, target, scheduler=scheduler, workers=workers, resume=resume, retries=retries, progress=progress)
    document = result.to_dict()
    write_text_atomic(target / "summary.json", dumps(document))
    if report:
        from ..report.render import write_sweep_report

        write_sweep_report(result, target / "report.html")
    for row in result.failed.itertuples(index=False):
        click.echo(f"mechsim: sweep: point {row.point}: {row.status}: {row.message}", err=True)
    if as_json:
        click.echo(json.dumps({"case": document["case"], "points": document["points"], "failed": document["failed"],
                               "table": document["table"]}))
    else:
        counts = ", ".join(f"{n} {s}" for s, n in result.counts.items() if n)
        click.echo(f"sweep: {loaded.name}: {len(plan.points)} points ({counts}), {result.ran} run now in "
                   f"{result.wall_time_s:.1f} s  table: {result.table_path}")
    sys.exit(result.exit_code)
