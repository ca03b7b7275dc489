"""Read a case file, validate it completely, and return a frozen :class:`Case`.

All problems (YAML, schema, cross references, physics) are collected and raised together as
one :class:`~mechsim.errors.CaseError`, each as ``FILE:LINE: dotted.key: sentence``. Nothing
downstream ever sees an invalid case.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path

from ..errors import CaseError, Problem
from . import checks, registry  # noqa: F401 (registry: the built-in model kinds)
from .fields import INVALID, Context, parse_object
from .schema import CaseSpec
from .yamlio import YamlError, parse_yaml, paused_gc


@dataclass(frozen=True)
class Case:
    """A validated case: the typed description plus where it came from."""

    spec: CaseSpec
    path: Path | None
    digest: str
    locations: dict[str, int] = dataclasses.field(default_factory=dict, compare=False, repr=False)

    @property
    def name(self) -> str:
        assert self.spec.name is not None  # filled in by the loader
        return self.spec.name

    @property
    def description(self) -> str:
        return self.spec.description

    @property
    def model(self):
        return self.spec.model

    @property
    def analyses(self):
        return self.spec.analyses

    @property
    def base_dir(self) -> Path:
        return self.path.parent if self.path is not None else Path.cwd()

    def problem(self, path: str, message: str):
        """A :class:`Problem` at a key of this case (for errors found after loading)."""
        probe = path
        while probe and probe not in self.locations:
            cut = max(probe.rfind("."), probe.rfind("["))
            probe = probe[:cut] if cut > 0 else ""
        return Problem(str(self.path) if self.path else "<case>", self.locations.get(probe, 0), path, message)

    def resolve(self, relative: str) -> Path:
        """A data file named in the case, relative to the case file's folder."""
        candidate = Path(relative).expanduser()
        return candidate if candidate.is_absolute() else self.base_dir / candidate


def load_case(path: str | Path) -> Case:
    """Load and validate a case file.

    Raises
    ------
    CaseError
        With every problem found: unreadable file, YAML syntax, unknown or missing keys, wrong
        units, dangling references, physically impossible models.
    """
    path = Path(path)
    display = str(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise CaseError([Problem(display, 0, "", "file not found")]) from None
    except IsADirectoryError:
        raise CaseError([Problem(display, 0, "", "is a folder, not a case file")]) from None
    except OSError as exc:
        raise CaseError([Problem(display, 0, "", f"cannot read: {exc.strerror or exc}")]) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise CaseError([Problem(display, line, "", "not UTF-8 text (is this a case file?)")]) from None
    return case_from_text(text, display, path=path, digest=hashlib.sha256(raw).hexdigest())


def case_from_text(text: str, filename: str = "<case>", *, path: Path | None = None, digest: str | None = None) -> Case:
    """Validate case text (the loader without the file system; used by tests and tools)."""
    with paused_gc():  # ~10^6 objects for a 20,000-body case, none garbage (see paused_gc)
        try:
            tree = parse_yaml(text, filename)
        except YamlError as exc:
            raise CaseError(exc.problems) from None
        ctx = Context(filename)
        ctx.lines[""] = tree.line
        spec = parse_object(CaseSpec, tree, "", ctx)
        if spec is not INVALID:
            if spec.name is None:
                stem = path.stem if path is not None else "case"
                spec = dataclasses.replace(spec, name=stem)
            checks.check_case(spec, ctx, base_dir=path.parent if path is not None else None)
    if ctx.problems:
        raise CaseError(sorted(ctx.problems, key=lambda p: (p.line, p.path)))
    if digest is None:
        digest = hashlib.sha256(text.encode()).hexdigest()
    return Case(spec=spec, path=path, digest=digest, locations=dict(ctx.lines))
