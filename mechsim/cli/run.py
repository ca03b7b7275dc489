"""``mechsim run``: every analysis a case declares, then the report."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..errors import EXIT_ANALYSIS_FAILED, EXIT_CHECK_FAILED
from .options import case_argument, progress


@click.command(epilog="""\b
Examples:
  mechsim run cases/sicomat_5m4s.yaml
  mechsim run cases/sicomat_5m4s.yaml -o /tmp/5m4s
  mechsim run cases/emps.yaml --no-pdf          # HTML only, exit 1 if a check fails
  SOURCE_DATE_EPOCH=1700000000 mechsim run cases/emps.yaml   # byte-identical reports
Writes DIR/summary.json, one CSV table per analysis, DIR/report.html and DIR/report.pdf
(unless --no-pdf). The folder is built aside and renamed into place: a failed run leaves the previous
results untouched. Exit code 0: all acceptance checks passed (or none declared); 1: a check
failed; 2: bad input; 3: an analysis failed (the report still shows the analyses that succeeded, and
which one failed with its message).
""")
@case_argument
@click.option("-o", "--output", "output_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Output folder (default: output/<case name>/).")
@click.option("--pdf/--no-pdf", default=True, show_default=True, help="Also write report.pdf (WeasyPrint, needs Pango).")
def run(case: str, output_dir: Path | None, pdf: bool) -> None:
    """Run the analyses of CASE and write its results and report."""
    from .. import api

    loaded = api.load_case(case)
    target = output_dir or Path("output") / loaded.name
    if loaded.analyses.sweep is not None:
        progress(f"{loaded.name}: analyses.sweep is left out here; run it with mechsim sweep {case}")
    result = api.run_case(loaded, progress=lambda name: progress(f"{loaded.name}: {name} analysis"), keep_going=True)
    progress(f"{loaded.name}: writing report")
    document = api.write_outputs(result, target, pdf=pdf)
    for failure in document.get("failures", ()):
        click.echo(f"{loaded.name}: {failure}", err=True)
    for name, message in result.failed.items():
        click.echo(f"mechsim: error: {name} analysis failed: {message}", err=True)
    click.echo(f"{loaded.name}: {document['status']}  report: {target / 'report.html'}")
    if result.failed:  # the report has what succeeded; the failure still fails the command
        sys.exit(EXIT_ANALYSIS_FAILED)
    if document["status"] != "passed":
        sys.exit(EXIT_CHECK_FAILED)
