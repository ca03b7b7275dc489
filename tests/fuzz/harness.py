"""Run mutated inputs through mechsim in isolated child processes and classify what happened.

Each input runs in a child forked from a warmed-up parent (compiled kernels loaded, one
simulation per measured case done), with a wall-clock limit per command and a memory limit, so a
hang or a memory blow-up is caught and reported instead of stopping the campaign. Commands run
in-process through click's test runner: the same error funnel and exit codes as the console.

Outcomes (one per command run):

``ok`` exit 0; ``check failed`` exit 1 (an acceptance check failed); ``rejected`` exit 2 with a
clean message (case problems as ``FILE:LINE: key: message``, other errors as one
``mechsim: error: ...`` line naming what is wrong); ``analysis failed`` exit 3 with a message in
the user's terms. Defects: ``crash`` (``internal error``, a traceback, an exception escaping,
a child killed), ``hang`` (a command over the limit), ``unclean`` (exit 2 or 3 whose message
has no location, or raw library text), ``warning`` (a Python warning printed to the user),
``silent pass`` (acceptance passed on measured data covering less of the simulated span than
the acceptance threshold; measured independently from the written tables).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import re
import select
import signal
import time
import traceback
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from .corpus import CASES, DATA, Input, case_input, measurement_input

COMMAND_TIMEOUT = 60.0  # s: a command running longer is a hang (issue 18)
MEMORY_LIMIT = 4 * 1024**3  # bytes of resident memory before a child is stopped as a crash
MIN_OVERLAP = 0.95  # the default acceptance threshold of measured span / simulated span

DEFECTS = ("crash", "hang", "unclean", "warning", "silent pass")
GOOD = ("ok", "check failed", "rejected", "analysis failed")

# raw library text that must not reach a user (issue 18 item 14): say what failed in their terms
RAW = re.compile(r"zero-size array|Numerical result out of range|object has no attribute|NoneType|operands could not be "
                 r"broadcast|index \d+ is out of bounds|cannot reshape|Errno|not supported between instances|"
                 r"unhashable type|invalid literal for|list index out of range|tuple index out of range|KeyError|"
                 r"math domain error|float division by zero|division by zero|singular matrix|Singular matrix|"
                 r"array must not contain infs or NaNs|could not convert|unsupported operand|must be real number|"
                 r"array of sample points is empty|LinAlgError|takes \d+ positional|got an unexpected keyword|"
                 r"must have the same shape|object is not subscriptable|is not iterable|maximum recursion depth")
WARNING_LINE = re.compile(r"^\S+:\d+: \w*Warning: |^\w*Warning: ", re.MULTILINE)  # as Python prints a warning


@dataclass
class Outcome:
    input: str  # "case:123" or "measurement:45"
    base: str
    mutation: str
    command: str
    category: str
    exit_code: int | None
    message: str = ""
    seconds: float = 0.0


@dataclass
class Figures:
    """What a campaign found."""

    inputs: int = 0
    case_inputs: int = 0
    measurement_inputs: int = 0
    commands: int = 0
    categories: Counter = field(default_factory=Counter)
    inputs_rejected: int = 0  # inputs whose every outcome is a clean rejection (validation or import)
    defects: list[Outcome] = field(default_factory=list)
    seconds: float = 0.0

    def add(self, outcomes: list[Outcome]) -> None:
        self.inputs += 1
        self.commands += len(outcomes)
        for o in outcomes:
            self.categories[o.category] += 1
            if o.category in DEFECTS:
                self.defects.append(o)
        if outcomes and any(o.category == "rejected" for o in outcomes):
            self.inputs_rejected += 1

    def to_dict(self) -> dict:
        return {"inputs": self.inputs, "case_inputs": self.case_inputs, "measurement_inputs": self.measurement_inputs,
                "command_runs": self.commands, "inputs_cleanly_rejected": self.inputs_rejected,
                "outcomes": dict(sorted(self.categories.items())),
                "crashes": self.categories["crash"], "hangs": self.categories["hang"],
                "silent_passes": self.categories["silent pass"], "unclean_messages": self.categories["unclean"],
                "leaked_warnings": self.categories["warning"], "seconds": round(self.seconds, 1),
                "defects": [o.__dict__ for o in self.defects]}


# --------------------------------------------------------------------------------- isolation
class Child:
    """``function(*args)`` running in a forked child, its result coming back through a pipe."""

    def __init__(self, function, args: tuple, timeout: float, tag=None):
        read_end, write_end = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child
            os.close(read_end)
            code = 0
            try:
                payload = pickle.dumps(("ok", function(*args)))
            except BaseException as exc:  # noqa: BLE001 -- everything is reported to the parent
                payload = pickle.dumps(("error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"))
                code = 1
            with os.fdopen(write_end, "wb") as pipe:
                pipe.write(payload)
            os._exit(code)
        os.close(write_end)
        self.pid, self.fd, self.tag = pid, read_end, tag
        self.deadline = time.monotonic() + timeout
        self.chunks: list[bytes] = []
        self.verdict: str | None = None
        self.done = False

    def fileno(self) -> int:
        return self.fd

    def read(self) -> None:
        chunk = os.read(self.fd, 1 << 20)
        if chunk:
            self.chunks.append(chunk)
        else:
            self.done = True

    def watch(self) -> None:
        """Stop a child over its time or memory."""
        if self.done:
            return
        if time.monotonic() > self.deadline:
            self.verdict, self.done = "hang", True
        elif _resident(self.pid) > MEMORY_LIMIT:
            self.verdict, self.done = f"crash: more than {MEMORY_LIMIT / 1024**3:.0f} GB of memory", True

    def result(self):
        """(result, None) or (None, "hang" | "crash: ..."); reaps the child."""
        if self.verdict is not None:
            os.kill(self.pid, signal.SIGKILL)
        _, status = os.waitpid(self.pid, 0)
        os.close(self.fd)
        if self.verdict is not None:
            return None, self.verdict
        if not self.chunks:
            how = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) else "no result"
            return None, f"crash: the child died ({how})"
        kind, value = pickle.loads(b"".join(self.chunks))
        if kind == "error":
            return None, f"crash: {value}"
        return value, None


def run_children(starts, jobs: int, on_result) -> None:
    """Start children from the iterable ``starts`` (callables returning a Child), ``jobs`` at a
    time; ``on_result(child, result, failure)`` as each finishes."""
    pending = iter(starts)
    running: list[Child] = []
    exhausted = False
    while running or not exhausted:
        while not exhausted and len(running) < jobs:
            start = next(pending, None)
            if start is None:
                exhausted = True
            else:
                running.append(start())
        if not running:
            break
        ready, _, _ = select.select(running, [], [], 0.5)
        for child in ready:
            child.read()
        for child in running:
            child.watch()
        for child in [c for c in running if c.done]:
            running.remove(child)
            result, failure = child.result()
            on_result(child, result, failure)


def isolated(function, *args, timeout: float):
    """``function(*args)`` in a forked child; (result, None) or (None, "hang" | "crash: ...")."""
    out = []
    run_children([lambda: Child(function, args, timeout)], 1, lambda child, result, failure: out.append((result, failure)))
    return out[0]


def _resident(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/statm") as handle:
            return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


class _Timeout(BaseException):
    """A command over its limit (BaseException: mechsim's error funnel must not catch it)."""


def _alarm(signum, frame):
    raise _Timeout()


class _RawStderr:
    """What is written to file descriptor 2 meanwhile (a library's own log handler, C code):
    a user's console shows it beside mechsim's messages."""

    def __enter__(self):
        import sys
        import tempfile

        sys.stderr.flush()
        self.file = tempfile.TemporaryFile()
        self.saved = os.dup(2)
        os.dup2(self.file.fileno(), 2)
        return self

    def __exit__(self, *exc):
        import sys

        sys.stderr.flush()
        os.dup2(self.saved, 2)
        os.close(self.saved)
        self.file.seek(0)
        self.text = self.file.read().decode("utf-8", "replace")
        self.file.close()
        return False


def invoke(args: list[str], timeout: float = COMMAND_TIMEOUT) -> tuple[int | None, str, str, str | None, float]:
    """One mechsim command in this process: (exit code, stdout, stderr, escaped exception, seconds)."""
    import warnings

    from click.testing import CliRunner

    from mechsim.cli import main

    warnings.resetwarnings()
    warnings.simplefilter("default")  # as a user's console shows them: printed, not raised
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    start = time.perf_counter()
    raw = _RawStderr()
    try:
        with raw:
            result = CliRunner().invoke(main, args, catch_exceptions=True)
    except _Timeout:
        return None, "", "", "hang", time.perf_counter() - start
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    seconds = time.perf_counter() - start
    escaped = None
    stderr = result.stderr + raw.text
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        if isinstance(result.exception, _Timeout):
            return None, result.stdout, stderr, "hang", seconds
        escaped = f"{type(result.exception).__name__}: {result.exception}"
    return result.exit_code, result.stdout, stderr, escaped, seconds


# --------------------------------------------------------------------------------- classification
_WHOLE_FILE = ("file not found", "is a folder", "cannot read", "not UTF-8", "YAML syntax error", "YAML error", "larger than",
               "nesting too deep", "document expands", "nesting deeper", "expected a mapping")


def classify(command: str, code: int | None, stdout: str, stderr: str, escaped: str | None, case_file: str) -> tuple[str, str]:
    """(category, message) of one command run."""
    text = stdout + stderr
    if escaped == "hang" or code is None:
        return "hang", f"over {COMMAND_TIMEOUT:g} s"
    if escaped is not None:
        return "crash", escaped
    if "internal error" in stderr or "Traceback (most recent call last)" in text:
        return "crash", _tail(stderr)
    if WARNING_LINE.search(stderr):
        return "warning", _tail(stderr)
    if code in (0, 1):
        return ("ok" if code == 0 else "check failed"), ""
    if code == 2:
        lines = [line for line in stderr.splitlines() if line.strip()]
        problems = [line for line in lines if line.startswith(case_file)]
        if problems:
            for line in problems:
                rest = line[len(case_file):]
                located = re.match(r"^:\d+: \S.*", rest)
                whole = rest.startswith(": ") and any(word in rest for word in _WHOLE_FILE)
                if not (located or whole):
                    return "unclean", f"problem without a line: {line}"
            if raw_text(stderr):
                return "unclean", _tail(stderr)
            return "rejected", problems[0]
        if any(line.startswith(("mechsim: error: ", "Error: ", "Usage: ")) for line in lines) and not raw_text(stderr):
            return "rejected", _tail(stderr)
        return "unclean", _tail(stderr) or "exit 2 without a message"
    if code == 3:
        if raw_text(stderr) or "mechsim: error: " not in stderr:
            return "unclean", _tail(stderr) or "exit 3 without a message"
        return "analysis failed", _tail(stderr)
    return "crash", f"exit code {code}: {_tail(stderr)}"


_LIBRARY = re.compile(r"\((?:python-can|cantools|asammdf|scipy|numpy|pandas|zip|mechsim|python|control|numba|[A-Za-z0-9 .]+ "
                      r"reader)[: ].*$", re.MULTILINE)


def raw_text(message: str) -> bool:
    """Raw library text in a message, outside a part labelled as a reading library's own words."""
    return RAW.search(_LIBRARY.sub("", message)) is not None


def _tail(text: str, lines: int = 4) -> str:
    return "\n".join(text.strip().splitlines()[-lines:])


# --------------------------------------------------------------------------------- commands
ANALYSIS_COMMANDS = ("modal", "simulate", "reduce-balanced", "reduce-modal", "reduce-lumping", "frequency", "tune", "run")


def commands_for(index: int, text: bytes, every_run: int) -> list[str]:
    """Two analysis commands of a valid case (rotating by the input's index, so that across a
    campaign every command meets every case), plus ``run`` on every ``every_run``-th input."""
    source = text.decode("utf-8", "replace")
    chosen = []
    if re.search(r"^\s*simulate:", source, re.MULTILINE):
        chosen.append(("simulate", "frequency", "tune", "modal")[index % 4])
    else:
        chosen.append("modal")
    others = [c for c in ANALYSIS_COMMANDS[:-1] if c not in chosen]
    chosen.append(others[(index // 4) % len(others)])
    if every_run and index % every_run == 0:
        chosen.append("run")
    return chosen


def _args(command: str, case: Path, scratch: Path) -> list[str]:
    if command == "modal":
        return ["modal", str(case), "--json"]
    if command == "simulate":
        return ["simulate", str(case), "--json"]
    if command == "reduce-balanced":
        return ["reduce", str(case), "--method", "balanced", "--order", "2", "--json"]
    if command == "reduce-modal":
        return ["reduce", str(case), "--method", "modal", "--order", "1", "--json"]
    if command == "reduce-lumping":
        return ["reduce", str(case), "--method", "lumping", "--fmax", "100", "--json"]
    if command == "frequency":
        return ["frequency", str(case), "--json"]
    if command == "tune":
        return ["tune", str(case), "--json"]
    if command == "run":
        return ["-q", "run", str(case), "--no-pdf", "-o", str(scratch / "out")]
    if command == "validate":
        return ["validate", str(case)]
    raise ValueError(command)


def _workspace(scratch: Path) -> None:
    """A case folder whose ``data`` is the bundled data (cases name their files relative to it)."""
    scratch.mkdir(parents=True, exist_ok=True)
    link = scratch / "data"
    if not link.exists():
        link.symlink_to(DATA, target_is_directory=True)


def run_case_input(item: Input, scratch: Path, every_run: int, timeout: float = COMMAND_TIMEOUT) -> list[Outcome]:
    """validate, then (if valid) analysis commands; runs in the child."""
    _workspace(scratch)
    case = scratch / f"case_{item.index}{item.suffix}"
    case.write_bytes(item.data)
    outcomes = []
    name = f"case:{item.index}"
    code, out, err, escaped, seconds = invoke(_args("validate", case, scratch), timeout)
    category, message = classify("validate", code, out, err, escaped, str(case))
    outcomes.append(Outcome(name, item.base, item.mutation, "validate", category, code, message, seconds))
    if category != "ok":
        return outcomes
    for command in commands_for(item.index, item.data, every_run):
        code, out, err, escaped, seconds = invoke(_args(command, case, scratch), timeout)
        category, message = classify(command, code, out, err, escaped, str(case))
        if command == "run" and category == "ok":
            category, message = _check_overlap(scratch / "out", case, category, message)
        outcomes.append(Outcome(name, item.base, item.mutation, command, category, code, message, seconds))
    return outcomes


def _case_threshold(case_file: Path) -> tuple[float, tuple[float, float] | None]:
    """(min_overlap, window) as the case file sets them (defaults 0.95 and none)."""
    import yaml

    from .corpus import CaseLoader

    def number(value, default):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if isinstance(value, str):
            text = value.strip()
            scale = 0.01 if text.endswith("%") else 1.0
            for unit in ("%", "s"):
                text = text.removesuffix(unit).strip()
            try:
                return float(text) * scale
            except ValueError:
                return default
        return default

    try:
        measurement = (yaml.load(case_file.read_text(encoding="utf-8"), Loader=CaseLoader) or {}).get("measurement") or {}
    except (yaml.YAMLError, OSError, AttributeError):
        return MIN_OVERLAP, None
    window = measurement.get("window")
    if isinstance(window, list) and len(window) == 2:
        window = (number(window[0], -math.inf), number(window[1], math.inf))
    else:
        window = None
    return number(measurement.get("min_overlap", MIN_OVERLAP), MIN_OVERLAP), window


def _check_overlap(folder: Path, case_file: Path, category: str, message: str) -> tuple[str, str]:
    """A passed run with a comparison: the compared span against the simulated span (within the
    case's window), from the written tables (comparison.csv and simulate_<run>.csv), against the
    threshold the case sets -- not from mechsim's own coverage figures."""
    import pandas as pd

    summary_file = folder / "summary.json"
    if not summary_file.is_file():
        return "crash", "run exited 0 without summary.json"
    summary = json.loads(summary_file.read_text(encoding="utf-8"))
    if "compare" not in summary.get("analyses", {}) or summary.get("status") != "passed":
        return category, message
    compared = pd.read_csv(folder / "comparison.csv", index_col=0).index.to_numpy(dtype=float)
    run = summary["analyses"]["compare"]["run"]
    simulated = pd.read_csv(folder / f"simulate_{run}.csv", index_col=0).index.to_numpy(dtype=float)
    threshold, window = _case_threshold(case_file)
    start, stop = float(simulated[0]), float(simulated[-1])
    if window is not None:
        start, stop = max(start, window[0]), min(stop, window[1])
    covered = float(compared[-1] - compared[0]) if compared.size > 1 else 0.0
    if stop > start and covered < threshold * (stop - start) * (1 - 1e-9):
        return "silent pass", f"passed on {covered:g} s of {stop - start:g} s simulated (threshold {threshold:g})"
    return category, message


_SIMULATIONS: dict[str, object] = {}
# simulated once before forking: the children then share the compiled kernels these cases load
WARM_CASES = ("sicomat_5m4s_axis.yaml", "bldc_linear_actuator.yaml", "aew_radar_scanner.yaml", "six_axis_frame.yaml")


def warm_up(scratch: Path, cases: tuple[str, ...] = WARM_CASES, measured: bool = True) -> None:
    """Load the compiled kernels and simulate the measured cases once, before forking children."""
    from mechsim import api

    _workspace(scratch)
    if measured:
        from .corpus import prepare

        prepare(scratch / "corpus")
        for name in ("emps.yaml", "emps_can.yaml"):
            case = api.load_case(CASES / name)
            _SIMULATIONS[name] = (case, api.build_system(case), api.simulate(case))
    for name in cases:
        api.simulate(api.load_case(CASES / name))


def run_measurement_input(item: Input, scratch: Path, every_run: int, timeout: float = COMMAND_TIMEOUT) -> list[Outcome]:
    """The importer and the comparison (on the case's simulation, done once in the parent), and
    on every ``every_run``-th input the whole ``run`` command; runs in the child."""
    import warnings

    from mechsim import api
    from mechsim.errors import AnalysisError, CaseError, DataError, MechsimError
    from mechsim.pipeline import read_case_measurement, run_analysis

    _workspace(scratch)
    file_name = re.search(r"file: (measured_\d+\.\w+)|dbc: (measured_\d+\.\w+)", item.case_text)
    data_file = scratch / (file_name.group(1) or file_name.group(2))
    data_file.write_bytes(item.data)
    case_file = scratch / f"case_{item.index}.yaml"
    case_file.write_text(item.case_text, encoding="utf-8")
    name = f"measurement:{item.index}"
    outcomes = []
    code, out, err, escaped, seconds = invoke(_args("validate", case_file, scratch), timeout)
    category, message = classify("validate", code, out, err, escaped, str(case_file))
    outcomes.append(Outcome(name, item.base, item.mutation, "validate", category, code, message, seconds))
    if category != "ok":
        return outcomes
    base = "emps_can.yaml" if item.base in ("blf", "asc", "trc", "candump", "mf4", "dbc") else "emps.yaml"
    _, system, simulation = _SIMULATIONS[base]
    start = time.perf_counter()
    warnings.resetwarnings()
    raw = _RawStderr()
    with raw, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, timeout)
        try:
            case = api.load_case(case_file)
            read_case_measurement(case)
            comparison = run_analysis("compare", case, system, case.spec.measurement, {"simulate": simulation})
            category, message = ("ok" if comparison.passed else "check failed"), ""
            if comparison.passed:
                run = simulation.runs[comparison.run]
                span = float(run.time[-1] - run.time[0])
                signal_ = next(iter(comparison.signals.values()))
                covered = float(signal_.time[-1] - signal_.time[0])
                if covered < MIN_OVERLAP * span - 1e-9:
                    category, message = "silent pass", f"passed on {covered:g} s of {span:g} s simulated"
        except _Timeout:
            category, message = "hang", f"compare over {timeout:g} s"
        except (DataError, CaseError) as exc:
            category, message = "rejected", str(exc).splitlines()[0]
            named = (data_file.name, "emps_drive.dbc", "emps_reencoded_from_measurements")  # the mutant, or what it is read with
            if isinstance(exc, DataError) and not any(name in str(exc) for name in named):
                category, message = "unclean", f"does not name the file: {exc}"
            if raw_text(str(exc)):
                category = "unclean"
        except AnalysisError as exc:
            category, message = ("unclean" if raw_text(str(exc)) else "analysis failed"), str(exc)
        except MechsimError as exc:
            category, message = ("unclean" if raw_text(str(exc)) else "rejected"), str(exc)
        except Exception as exc:  # noqa: BLE001 -- the defects this campaign exists for
            category, message = "crash", f"{type(exc).__name__}: {exc}"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        if category in GOOD and caught:
            category, message = "warning", "; ".join(f"{w.category.__name__}: {w.message}" for w in caught[:3])
    if category in GOOD and raw.text.strip():
        category, message = "warning", f"printed on stderr: {_tail(raw.text)}"
    outcomes.append(Outcome(name, item.base, item.mutation, "import+compare", category, None, message, time.perf_counter() - start))
    if every_run and item.index % every_run == 0:
        code, out, err, escaped, seconds = invoke(_args("run", case_file, scratch), timeout)
        category, message = classify("run", code, out, err, escaped, str(case_file))
        if category == "ok":
            category, message = _check_overlap(scratch / "out", case_file, category, message)
        outcomes.append(Outcome(name, item.base, item.mutation, "run", category, code, message, seconds))
    return outcomes


# --------------------------------------------------------------------------------- campaign
def run_input(seed: int, kind: str, index: int, folder: Path, every_run: int, timeout: float) -> list[Outcome]:
    """Make input ``kind:index`` and run it (in the child: making a CAN log takes a while too)."""
    folder.mkdir(parents=True, exist_ok=True)
    if kind == "case":
        return run_case_input(case_input(seed, index), folder, every_run, timeout)
    return run_measurement_input(measurement_input(seed, index, folder), folder, every_run, timeout)


def campaign(seed: int, case_inputs: int, measurement_inputs: int, scratch: Path, *, every_run: int = 25,
             timeout: float = COMMAND_TIMEOUT, progress=None, only: list[str] | None = None, jobs: int = 1,
             warm: tuple[str, ...] = WARM_CASES) -> Figures:
    """Build and run the inputs, ``jobs`` children at a time; ``only``: a list like
    ["case:12", "measurement:3"] to rerun."""
    import shutil

    start = time.perf_counter()
    warm_up(scratch / "warm", warm if case_inputs or only else (), measured=bool(measurement_inputs or only))
    figures = Figures()
    work = [("case", i) for i in range(case_inputs)] + [("measurement", i) for i in range(measurement_inputs)]
    if only:
        work = [(kind, int(index)) for kind, index in (item.split(":") for item in only)]
    done = [0]

    def starter(kind: str, index: int):
        def start_child() -> Child:
            # validate, up to three commands and the comparison, each with its own limit
            return Child(run_input, (seed, kind, index, scratch / f"{kind}_{index}", every_run, timeout), timeout * 5 + 60,
                         tag=(kind, index))
        return start_child

    def finished(child: Child, result, failure) -> None:
        kind, index = child.tag
        if kind == "case":
            figures.case_inputs += 1
        else:
            figures.measurement_inputs += 1
        if failure is not None:
            folder = scratch / f"{kind}_{index}"
            folder.mkdir(parents=True, exist_ok=True)
            item = case_input(seed, index) if kind == "case" else measurement_input(seed, index, folder)
            category = "hang" if failure == "hang" else "crash"
            result = [Outcome(f"{kind}:{index}", item.base, item.mutation, "(child)", category, None, failure[:2000])]
        figures.add(result)
        shutil.rmtree(scratch / f"{kind}_{index}", ignore_errors=True)
        done[0] += 1
        if progress is not None:
            progress(done[0], len(work), result)

    run_children((starter(kind, index) for kind, index in work), max(1, jobs), finished)
    figures.seconds = time.perf_counter() - start
    return figures
