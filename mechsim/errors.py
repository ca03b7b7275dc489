"""Exception hierarchy of mechsim.

Every error a user can cause or meet derives from :class:`MechsimError` and carries an exit
code, so the command line has one place (``mechsim.cli.errors``) that turns it into a message
and an exit status. Nothing here imports numpy or click.
"""

from __future__ import annotations

from dataclasses import dataclass

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_ANALYSIS_FAILED = 3


class MechsimError(Exception):
    """Base class of all errors mechsim raises on purpose."""

    exit_code = EXIT_ANALYSIS_FAILED


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input file, located as precisely as we can.

    ``line`` is 1-based; 0 means the whole file. ``path`` is the dotted key path inside the
    document (``model.bodies[1].mass``); empty for the document itself.
    """

    file: str
    line: int
    path: str
    message: str

    def __str__(self) -> str:
        location = f"{self.file}:{self.line}" if self.line else self.file
        return f"{location}: {self.path}: {self.message}" if self.path else f"{location}: {self.message}"


class CaseError(MechsimError):
    """A case file (or a file it names) is invalid. Holds every problem found, not just the first."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, problems: list[Problem] | tuple[Problem, ...]):
        self.problems = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class DataError(MechsimError):
    """A measurement or model data file cannot be read or is implausible."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, file: str, message: str, *, line: int = 0, frame: int | None = None):
        self.file = str(file)
        self.line = line
        self.frame = frame
        where = self.file
        if line:
            where += f":{line}"
        if frame is not None:
            where += f": frame {frame}"
        super().__init__(f"{where}: {message}")


class ModelError(MechsimError):
    """A case is well-formed but describes a system that cannot be built (e.g. a singular mass matrix)."""

    exit_code = EXIT_BAD_INPUT


class ArgumentError(MechsimError):
    """A value given to a command or an API function (not read from the case file) does not fit
    the case, e.g. a reduced order above the model's order. ``name`` is the argument."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, name: str, message: str):
        self.name = name
        self.message = message
        super().__init__(f"{name}: {message}")


class AnalysisError(MechsimError):
    """An analysis could not produce a trustworthy result (infeasible tuning, solver failure)."""

    exit_code = EXIT_ANALYSIS_FAILED


class OutputError(MechsimError):
    """An output path the user gave (or the default one) cannot be written: a read-only folder,
    a file where a folder is needed, a file system that takes no files. The user's to fix."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, path: str, reason: str):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"cannot write {self.path}: {reason}")


class ReportError(MechsimError):
    """A report or result file could not be written."""

    exit_code = EXIT_ANALYSIS_FAILED
