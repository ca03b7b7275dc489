"""``mechsim batch``: every case of folders or files, each in its own process, for nightly CI."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .options import progress


@click.command(epilog="""\b
Examples:
  mechsim batch cases/
  mechsim batch cases/ -o output/ --junit output/junit.xml --jobs 2 --timeout 600
  mechsim batch cases/emps.yaml cases/emps_pulses.yaml --no-pdf
  mechsim batch cases/ --scheduler tcp://10.0.0.5:8786      # the cases on a Dask cluster (shared file system)
Writes OUTPUT/<case>/ (report and results of each case), OUTPUT/index.html (all cases, status,
key metrics, links) and OUTPUT/summary.json. Exit code: 0 everything passed, 1 an acceptance
check failed, 2 bad input, 3 a case crashed or timed out (the most severe wins).
""")
@click.argument("paths", nargs=-1, type=click.Path(exists=True, path_type=Path))
@click.option("-o", "--output", "output_dir", type=click.Path(file_okay=False, path_type=Path), default=Path("output"),
              show_default=True, help="Output folder.")
@click.option("--junit", "junit_file", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write JUnit XML (one test per case and per acceptance check).")
@click.option("-j", "--jobs", type=click.IntRange(min=1), default=1, show_default=True, help="Cases run at the same time.")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Seconds before a case is stopped and reported as crashed (default: no limit).")
@click.option("--pdf/--no-pdf", default=True, show_default=True, help="Write each case's report.pdf too.")
@click.option("--scheduler", default=None,
              help="Run the cases on Dask workers: local (a LocalCluster of --jobs workers) or tcp://HOST:PORT; the case "
                   "files and the output folder must be on a file system every worker sees at the same paths.")
def batch(paths: tuple[Path, ...], output_dir: Path, junit_file: Path | None, jobs: int, timeout: float | None, pdf: bool,
          scheduler: str | None) -> None:
    """Run every case in PATHS (files or folders; default: cases/)."""
    from ..batch import collect_cases, run_batch
    from ..errors import CaseError, Problem
    from ..io.junit import junit_xml
    from ..io.results import dumps, write_text_atomic
    from ..report.render import render_index

    files = collect_cases(list(paths) or [Path("cases")])
    if not files:
        raise CaseError([Problem(str(p), 0, "", "no case files (*.yaml) here") for p in (paths or (Path("cases"),))])
    for target in [output_dir / "summary.json"] + ([junit_file] if junit_file is not None else []):
        probe_output(target)  # before hours of cases, not after
    where = f"on Dask ({scheduler})" if scheduler else f"{jobs} at a time"
    progress(f"batch: {len(files)} case(s), {where} -> {output_dir}/")
    result = run_batch(files, output_dir, jobs=jobs, timeout=timeout, pdf=pdf, progress=progress, scheduler=scheduler)
    write_text_atomic(output_dir / "summary.json", dumps(result.to_dict()))
    junit_name = None
    if junit_file is not None:
        write_text_atomic(junit_file, junit_xml(result))
        junit_name = junit_file.name
    write_text_atomic(output_dir / "index.html", render_index(result, junit_name))
    counts = result.counts
    click.echo(f"batch: {result.status}: " + ", ".join(f"{n} {s}" for s, n in counts.items() if n) + f"  index: {output_dir / 'index.html'}")
    sys.exit(result.exit_code)


def probe_output(path: Path) -> None:
    """Fail now, with the path and the reason, if ``path`` could not be written at the end."""
    import os
    import tempfile

    from ..io.results import output_error

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.is_dir():
            raise IsADirectoryError(21, "Is a directory")
        fd, probe = tempfile.mkstemp(prefix=f".{path.name}.probe-", dir=path.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise output_error(path, exc) from None
