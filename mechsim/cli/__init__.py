"""The mechsim command line: a thin click group; one module per command; one error funnel.

Commands are imported only when used, so ``mechsim validate`` never pays for matplotlib or
python-control.
"""

from __future__ import annotations

import importlib
import logging
import os
import sys

# mechsim's matrices are small (tens of states); OpenBLAS threads spinning beside the
# single-threaded simulation loop made it 30 % slower on two cores (measured), and waking them
# for a 13x13 expm costs more than the product. The CLI therefore runs BLAS single-threaded
# unless the user says otherwise. Must happen before numpy is imported.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import click  # noqa: E402

from .errors import run_guarded  # noqa: E402

COMMANDS = {
    "validate": "mechsim.cli.validate:validate",
    "batch": "mechsim.cli.batch:batch",
    "critical-speed": "mechsim.cli.critical_speed:critical_speed",
    "frequency": "mechsim.cli.frequency:frequency",
    "identify": "mechsim.cli.identify:identify",
    "kinematics": "mechsim.cli.kinematics:kinematics",
    "modal": "mechsim.cli.modal:modal",
    "rail-contact": "mechsim.cli.rail_contact:rail_contact",
    "reduce": "mechsim.cli.reduce:reduce",
    "run": "mechsim.cli.run:run",
    "simulate": "mechsim.cli.simulate:simulate",
    "sweep": "mechsim.cli.sweep:sweep",
    "tune": "mechsim.cli.tune:tune",
    "schema": "mechsim.cli.schema:schema",
}

EPILOG = """\b
Examples:
  mechsim validate cases/*.yaml
  mechsim modal cases/sicomat_5m4s.yaml --modes 5
  mechsim modal cases/sicomat_5m4s.yaml --json | python -m json.tool
  mechsim reduce cases/sicomat_5m4s.yaml --method balanced --order 6
  mechsim run cases/sicomat_5m4s.yaml -o output/5m4s
  mechsim simulate cases/emps.yaml --json
  mechsim kinematics cases/stewart_dietmaier.yaml --all
  mechsim rail-contact cases/rail_contact_s1002_uic60.yaml --json
  mechsim critical-speed cases/rail_manchester_straight.yaml --linear-only --json
  mechsim tune cases/sicomat_5m4s_axis.yaml -o output/axis_tuned.yaml
  mechsim identify cases/emps_identify.yaml -o output/emps_identified.yaml
  mechsim batch cases/ --junit output/junit.xml --jobs 2 --timeout 600
  mechsim sweep cases/sweep_5m4s_stiffness.yaml --workers 2

Exit codes: 0 ok, 1 an acceptance check failed, 2 bad input, 3 an analysis failed.
"""


def _print_version(ctx: click.Context, _param, value: bool) -> None:
    if not value or ctx.resilient_parsing:
        return
    from .. import __version__

    click.echo(f"mechsim, version {__version__}")
    ctx.exit()


class MechsimGroup(click.Group):
    """A click group that loads its commands lazily and funnels mechsim errors to exit codes."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, name: str):
        target = COMMANDS.get(name)
        if target is None:
            return None
        module, attribute = target.split(":")
        return getattr(importlib.import_module(module), attribute)

    def invoke(self, ctx: click.Context):
        debug = bool(ctx.params.get("debug"))
        return run_guarded(lambda: super(MechsimGroup, self).invoke(ctx), debug=debug)

    def main(self, args=None, *positional, **extra):
        """The console command (arguments from ``sys.argv``): the command's exit code without
        tearing the interpreter down. With numba's LLVM, SciPy and matplotlib loaded, Python's
        finalization (every module and object destroyed) took 0.25 s of CPU after a 4 ms
        simulation (``mechsim simulate cases/emps.yaml --json``: 1.02 -> 0.77 s, measured).
        Output is flushed and the atexit handlers run first; with another thread alive, or
        called with arguments (click's test runner, scripts) or ``standalone_mode=False``, it
        exits (or returns) as Python always does."""
        if args is not None or positional or not extra.get("standalone_mode", True):
            return super().main(args, *positional, **extra)
        try:
            super().main(args, **extra)
            code = 0
        except SystemExit as exit:
            code = exit.code
        _exit_at_once(code)


def _exit_at_once(code) -> None:
    """``sys.exit(code)`` without the interpreter's finalization, when nothing else runs."""
    import atexit
    import threading

    if not isinstance(code, int):
        if code is not None:  # sys.exit's rule: anything else is printed and is exit status 1
            print(code, file=sys.stderr)
        code = 0 if code is None else 1
    if threading.active_count() > 1:
        raise SystemExit(code)
    atexit._run_exitfuncs()  # logging.shutdown, temporary folders, multiprocessing's clean-up
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):  # a closed pipe (mechsim ... | head): as Python's own exit does, status 120
        code = code or 120
    os._exit(code)


@click.group(cls=MechsimGroup, epilog=EPILOG, context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.option("--version", is_flag=True, expose_value=False, is_eager=True, callback=_print_version,
              help="Show the version and exit.")
@click.option("-v", "--verbose", count=True, help="More log output on stderr (-vv for debug messages).")
@click.option("-q", "--quiet", is_flag=True, help="Only errors on stderr; no progress.")
@click.option("--debug", is_flag=True, help="Show Python tracebacks for errors.")
@click.pass_context
def main(ctx: click.Context, verbose: int, quiet: bool, debug: bool) -> None:
    """mechsim: dynamics of mechatronic drive trains from YAML case files.

    A case file describes a system (bodies, couplings, motors, controllers) and the analyses to
    run on it. Every quantity is SI inside; case files may write units ("5 mm", "3000 rpm").
    """
    level = logging.ERROR if quiet else (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbose, 2)]
    logging.basicConfig(level=level, stream=sys.stderr, format="mechsim: %(levelname)s: %(message)s", force=True)
    ctx.obj = {"debug": debug, "quiet": quiet, "verbose": verbose}
