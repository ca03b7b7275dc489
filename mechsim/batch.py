"""Run many cases for CI, each in its own process, and collect what they report.

Isolation is by process: a case that crashes the interpreter, leaks memory or hangs is killed
(``timeout``) and reported, and the others go on. Each case is ``mechsim run CASE -o DIR`` in a
child process; its exit code and its ``summary.json`` are the whole interface, so a batch sees
exactly what a user running the case by hand sees.

Exit code of a batch: the most severe of its cases -- 3 a case crashed (or timed out), 2 bad
input, 1 an acceptance check failed, 0 everything passed. Never a count.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .errors import EXIT_ANALYSIS_FAILED, EXIT_BAD_INPUT, EXIT_CHECK_FAILED, EXIT_OK

#: status of a case -> exit-code severity
SEVERITY = {"passed": EXIT_OK, "failed": EXIT_CHECK_FAILED, "bad input": EXIT_BAD_INPUT, "crashed": EXIT_ANALYSIS_FAILED}
CASE_SUFFIXES = (".yaml", ".yml")


def summary_checks(summary: dict | None) -> list[dict]:
    """Acceptance checks as a case's summary.json has them: signal, metric, value, limit, passed."""
    checks = [{"signal": signal, **check} for signal, entry in ((summary or {}).get("comparison") or {}).items()
              for check in entry.get("checks", ())]
    coverage = (summary or {}).get("coverage")
    if coverage:  # the measurement's coverage of the simulated span (issue 18)
        checks.append({"signal": "measurement", "metric": "overlap_fraction", "value": coverage["overlap"],
                       "limit": coverage["min_overlap"], "relation": ">=", "passed": coverage["passed"]})
    return checks


@dataclass(frozen=True)
class CaseOutcome:
    """What one case run produced."""

    file: Path
    name: str  # output folder name (the file stem, made unique)
    status: str  # passed | failed | bad input | crashed
    exit_code: int | None  # None: killed after the timeout
    wall_time_s: float
    output_dir: Path
    summary: dict | None  # the case's summary.json, when it wrote one
    message: str = ""  # what went wrong, from the case's stderr
    stderr: str = ""

    @property
    def checks(self) -> list[dict]:
        return summary_checks(self.summary)

    def to_dict(self, root: Path) -> dict:
        report = None
        if self.summary is not None:
            report = _relative(self.output_dir / "report.html", root)
        return {"case": (self.summary or {}).get("case", self.name), "file": str(self.file), "status": self.status,
                "exit_code": self.exit_code, "wall_time_s": self.wall_time_s, "output": _relative(self.output_dir, root),
                "report": report, "message": self.message, "comparison": (self.summary or {}).get("comparison"),
                "checks": self.checks}


@dataclass(frozen=True)
class BatchResult:
    outcomes: tuple[CaseOutcome, ...]
    output_dir: Path
    wall_time_s: float
    jobs: int
    timeout_s: float | None

    @property
    def counts(self) -> dict[str, int]:
        return {status: sum(o.status == status for o in self.outcomes) for status in SEVERITY}

    @property
    def exit_code(self) -> int:
        return max((SEVERITY[o.status] for o in self.outcomes), default=EXIT_OK)

    @property
    def status(self) -> str:
        return {EXIT_OK: "passed", EXIT_CHECK_FAILED: "failed", EXIT_BAD_INPUT: "bad input"}.get(self.exit_code, "crashed")

    def to_dict(self) -> dict:
        return {"status": self.status, "exit_code": self.exit_code, "wall_time_s": self.wall_time_s, "jobs": self.jobs,
                "timeout_s": self.timeout_s, "counts": self.counts,
                "cases": [o.to_dict(self.output_dir) for o in self.outcomes]}


def _relative(path: Path, root: Path) -> str:
    try:
        return Path(os.path.relpath(path, root)).as_posix()
    except ValueError:  # another drive on Windows
        return str(path)


def collect_cases(paths: list[Path]) -> list[Path]:
    """Case files from files and folders (folders: every *.yaml below, skipping hidden folders
    and data folders), in a stable order, each once."""
    found: list[Path] = []
    for path in paths:
        if path.is_dir():
            for candidate in sorted(path.rglob("*")):
                relative = candidate.relative_to(path).parts
                if candidate.suffix.lower() in CASE_SUFFIXES and candidate.is_file() and not any(
                        part.startswith(".") or part == "data" for part in relative[:-1]):
                    found.append(candidate)
        else:
            found.append(path)
    unique, seen = [], set()
    for path in found:
        key = path.resolve()
        if key not in seen:
            seen.add(key)
            unique.append(path)
    return unique


def output_names(files: list[Path]) -> list[str]:
    """One output folder name per case: the stem, with -2, -3 ... where stems repeat."""
    names, used = [], set()
    for path in files:
        name, n = path.stem, 1
        while name in used:
            n += 1
            name = f"{path.stem}-{n}"
        used.add(name)
        names.append(name)
    return names


_PROGRESS = re.compile(r"^mechsim: [^:]+: (\w+ analysis|writing report)$")


def _last_error(stderr: str) -> str:
    """The case's own error lines (its progress lines left out), the last few."""
    lines = [line for line in stderr.strip().splitlines() if line.strip() and not _PROGRESS.match(line)]
    return "\n".join(lines[-8:])


def run_one(file: Path, name: str, output_dir: Path, *, timeout: float | None, pdf: bool) -> CaseOutcome:
    """``mechsim run`` on one case in a child process."""
    target = output_dir / name
    command = [sys.executable, "-m", "mechsim", "run", str(file), "-o", str(target)]
    if not pdf:
        command.append("--no-pdf")
    start = time.perf_counter()
    try:
        completed = subprocess.run(command, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL,
                                   errors="replace")
    except subprocess.TimeoutExpired as expired:
        stderr = expired.stderr.decode("utf-8", "replace") if isinstance(expired.stderr, bytes) else (expired.stderr or "")
        return CaseOutcome(file, name, "crashed", None, time.perf_counter() - start, target, None,
                           f"timed out after {timeout:g} s and was stopped", stderr)
    elapsed = time.perf_counter() - start
    code = completed.returncode
    summary = None
    summary_file = target / "summary.json"
    if code in (EXIT_OK, EXIT_CHECK_FAILED) and summary_file.is_file():
        try:
            summary = json.loads(summary_file.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = None
    if code == EXIT_OK and summary is not None:
        status = "passed"
    elif code == EXIT_CHECK_FAILED and summary is not None:
        status = "failed"
    elif code == EXIT_BAD_INPUT:
        status = "bad input"
    else:
        status = "crashed"
    message = ""
    if status == "failed":
        message = "; ".join(f"{c['signal']}: {c['metric']} = {c['value']:.6g} (limit {c['relation']} {c['limit']:.6g})"
                            for c in summary_checks(summary) if not c["passed"])
    elif status != "passed":
        message = _last_error(completed.stderr) or f"exit code {code}"
        if code < 0:
            message = f"killed by signal {-code}. " + message
        elif code not in SEVERITY.values():
            message = f"exit code {code}. " + message
    return CaseOutcome(file, name, status, code, elapsed, target, summary, message, completed.stderr)


def run_batch(files: list[Path], output_dir: Path, *, jobs: int = 1, timeout: float | None = None, pdf: bool = False,
              progress: Callable[[str], None] | None = None, scheduler: str | None = None,
              retries: int = 3) -> BatchResult:
    """Run every case (``jobs`` at a time); outcomes in the order of ``files``.

    With ``scheduler`` (``local``: a Dask LocalCluster of ``jobs`` workers; ``tcp://HOST:PORT``: a
    running Dask scheduler) each case's ``mechsim run`` child is started by a Dask worker instead
    of a thread here: the case files and the output folder must then be on a file system every
    worker sees at the same paths. A case whose worker is lost is submitted again (``retries``
    times), then reported as crashed."""
    names = output_names(files)
    start = time.perf_counter()

    def report(done: int, outcome: CaseOutcome) -> None:
        if progress:
            extra = f": {outcome.message.splitlines()[0]}" if outcome.message else ""
            progress(f"[{done}/{len(files)}] {outcome.name}: {outcome.status} ({outcome.wall_time_s:.1f} s){extra}")

    if scheduler is not None:
        outcomes = _run_on_dask(files, names, output_dir, jobs, timeout, pdf, scheduler, retries, report, progress)
        return BatchResult(outcomes, output_dir, time.perf_counter() - start, jobs, timeout)
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = {pool.submit(run_one, file, name, output_dir, timeout=timeout, pdf=pdf): name for file, name in zip(files, names)}
        for done, future in enumerate(as_completed(futures), start=1):  # progress in finishing order
            report(done, future.result())
        outcomes = tuple(future.result() for future in futures)  # in the order of files
    return BatchResult(outcomes, output_dir, time.perf_counter() - start, jobs, timeout)


def _run_on_dask(files, names, output_dir, jobs, timeout, pdf, scheduler, retries, report, progress) -> tuple[CaseOutcome, ...]:
    from dask.distributed import as_completed as completed

    from .sweep import _lost, connect, dashboard_link

    client, cluster = connect(scheduler, jobs if scheduler == "local" else None)
    try:
        if progress:
            link = dashboard_link(client)
            workers = len(client.scheduler_info().get("workers", {}))
            progress(f"batch: on {workers} Dask worker(s) ({scheduler}){f', dashboard {link}' if link else ''}")
        attempts = [0] * len(files)
        outcomes: list[CaseOutcome | None] = [None] * len(files)

        def submit(i: int):
            attempts[i] += 1
            return client.submit(run_one, files[i].resolve(), names[i], output_dir.resolve(), timeout=timeout, pdf=pdf,
                                 pure=False, retries=0)

        futures = {submit(i): i for i in range(len(files))}
        queue = completed(list(futures), with_results=True, raise_errors=False)
        done = 0
        for future, result in queue:
            i = futures.pop(future)
            if future.status != "finished":
                error = result[1] if isinstance(result, tuple) else result
                if _lost(error) and attempts[i] <= retries:
                    again = submit(i)
                    futures[again] = i
                    queue.add(again)
                    continue
                result = CaseOutcome(files[i], names[i], "crashed", None, 0.0, output_dir / names[i], None,
                                     f"{type(error).__name__}: {error} (after {attempts[i]} attempt(s) on Dask)")
            outcomes[i] = result
            done += 1
            report(done, result)
        return tuple(outcomes)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
