"""``mechsim validate``: check case files without running anything."""

from __future__ import annotations

import click

from ..errors import EXIT_BAD_INPUT, CaseError
from .errors import report_error
from .options import json_option


@click.command(epilog="""\b
Examples:
  mechsim validate cases/sicomat_5m4s.yaml
  mechsim validate cases/*.yaml --json
""")
@click.argument("cases", nargs=-1, required=True, type=click.Path(dir_okay=False, path_type=str))
@json_option
def validate(cases: tuple[str, ...], as_json: bool) -> None:
    """Validate CASES: every problem of every file, as FILE:LINE: key: message.

    Exit code 0 when all files are valid, 2 when any is not.
    """
    from ..api import load_case
    from ..io.results import dumps

    report = []
    failed = False
    for path in cases:
        try:
            case = load_case(path)
        except CaseError as error:
            failed = True
            report.append({"file": path, "valid": False, "problems": [
                {"line": p.line, "key": p.path, "message": p.message} for p in error.problems]})
            if not as_json:
                report_error(error, writes=False)  # validate never writes results
            continue
        report.append({"file": path, "valid": True, "name": case.name, "problems": []})
        if not as_json:
            click.echo(f"ok  {path}  ({case.name}, model type {case.model.type})")
    if as_json:
        click.echo(dumps({"files": report}), nl=False)
    if failed:
        raise SystemExit(EXIT_BAD_INPUT)
