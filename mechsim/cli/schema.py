"""``mechsim schema``: the case-file key reference, generated from the schema itself."""

from __future__ import annotations

from pathlib import Path

import click


@click.command(epilog="""\b
Examples:
  mechsim schema | less
  mechsim schema --update cases/README.md     (refresh the generated block in place)
""")
@click.option("--update", "update", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Replace the generated key reference between its markers in this Markdown file.")
def schema(update: Path | None) -> None:
    """Print the reference of every case-file key (Markdown), with types, units and defaults."""
    from ..case.docs import BEGIN, END, key_reference
    from ..io.results import write_text_atomic

    reference = key_reference()
    if update is None:
        click.echo(reference, nl=False)
        return
    text = update.read_text(encoding="utf-8")
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < 0:
        raise click.ClickException(f"{update} has no generated block (markers {BEGIN!r} ... {END!r})")
    write_text_atomic(update, text[: start + len(BEGIN)] + "\n" + reference + text[end:])
    click.echo(f"updated {update}")
