"""Options shared by several commands."""

from __future__ import annotations

import click

case_argument = click.argument("case", type=click.Path(dir_okay=False, path_type=str))
json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout instead of a table.")


def is_quiet() -> bool:
    ctx = click.get_current_context(silent=True)
    return bool(ctx and ctx.find_root().obj and ctx.find_root().obj.get("quiet"))


def progress(message: str) -> None:
    """A progress line on stderr (never on stdout, which carries data)."""
    if not is_quiet():
        click.echo(f"mechsim: {message}", err=True)
