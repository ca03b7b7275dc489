"""The one place where errors become messages and exit codes."""

from __future__ import annotations

import sys
import traceback
from typing import Callable, TypeVar

import click

from ..errors import EXIT_ANALYSIS_FAILED, CaseError, MechsimError

T = TypeVar("T")


def report_error(error: MechsimError, *, writes: bool = True) -> None:
    """Print an error for the user; ``writes``: the command would have written results."""
    if isinstance(error, CaseError):
        for problem in error.problems:
            click.echo(str(problem), err=True)
        count = len(error.problems)
        outcome = "; no results were written" if writes else ""
        click.echo(f"mechsim: {count} problem{'s' if count != 1 else ''} found{outcome}", err=True)
    else:
        click.echo(f"mechsim: error: {error}", err=True)


def run_guarded(action: Callable[[], T], *, debug: bool) -> T:
    """Run a command; turn mechsim errors into a message and their exit code (traceback with --debug)."""
    try:
        return action()
    except MechsimError as error:
        if debug:
            traceback.print_exc()
        report_error(error)
        sys.exit(error.exit_code)
    except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException, SystemExit):
        raise
    except KeyboardInterrupt:
        click.echo("mechsim: interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:
        # the reader of stdout went away (`mechsim ... | head`): not an error of ours
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        sys.exit(0)
    except Exception as error:  # a bug in mechsim or a library: say so, keep the traceback behind --debug
        if debug:
            traceback.print_exc()
        click.echo(
            f"mechsim: internal error: {type(error).__name__}: {error}\n"
            "mechsim: this is a bug; run again with --debug for the traceback",
            err=True,
        )
        sys.exit(EXIT_ANALYSIS_FAILED)
