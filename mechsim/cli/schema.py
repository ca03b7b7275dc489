"""``mechsim schema``: the case-file key reference, generated from the schema itself."""

from __future__ import annotations

import click


@click.command(epilog="""\b
Examples:
  mechsim schema | less
""")
def schema() -> None:
    """Print the reference of every case-file key (Markdown), with types, units and defaults."""
    from ..case.docs import key_reference

    click.echo(key_reference(), nl=False)
