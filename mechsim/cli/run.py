"""``mechsim run``: every analysis a case declares, then the report."""

from __future__ import annotations

from pathlib import Path

import click

from .options import case_argument, progress


@click.command(epilog="""\b
Examples:
  mechsim run cases/sicomat_5m4s.yaml
  mechsim run cases/sicomat_5m4s.yaml -o /tmp/5m4s
Writes DIR/summary.json, one CSV table per analysis and DIR/report.html. The folder is built
aside and renamed into place: a failed run leaves the previous results untouched.
""")
@case_argument
@click.option("-o", "--output", "output_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Output folder (default: output/<case name>/).")
def run(case: str, output_dir: Path | None) -> None:
    """Run the analyses of CASE and write its results and report."""
    from ..case import load_case
    from ..pipeline import run_case, write_outputs

    loaded = load_case(case)
    target = output_dir or Path("output") / loaded.name
    result = run_case(loaded, progress=lambda name: progress(f"{loaded.name}: {name} analysis"))
    progress(f"{loaded.name}: writing report")
    document = write_outputs(result, target)
    click.echo(f"{loaded.name}: {document['status']}  report: {target / 'report.html'}")
