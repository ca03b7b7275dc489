"""``mechsim kinematics``: inverse and forward kinematics of a case's Stewart platform."""

from __future__ import annotations

import click

from .options import case_argument, json_option, progress


def _numbers(text: str | None, count: int, option: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        values = tuple(float(part) for part in text.replace(";", ",").split(","))
    except ValueError:
        raise click.BadParameter(f"expected {count} comma-separated numbers (SI: m, rad), got {text!r}", param_hint=option) from None
    if len(values) != count:
        raise click.BadParameter(f"expected {count} comma-separated numbers, got {len(values)}", param_hint=option)
    return values


@click.command(epilog="""\b
Examples:
  mechsim kinematics cases/stewart_platform.yaml --pose "0,0.37,0,0,0.05,0"
  mechsim kinematics cases/stewart_dietmaier.yaml --all --json
  mechsim kinematics cases/stewart_dietmaier.yaml --lengths "1,0.645275,1.086284,1.503439,1.281933,0.771071" --all
""")
@case_argument
@click.option("--pose", default=None, metavar='"x,y,z,rx,ry,rz"',
              help="Platform pose: centre of mass [m] and fixed-axis X-Y-Z angles [rad].")
@click.option("--lengths", default=None, metavar='"l1,...,l6"', help="Six leg lengths [m].")
@click.option("--all", "all_solutions", is_flag=True, default=None,
              help="Also every real forward solution of the leg lengths (a general 6-6 platform has up to 40).")
@json_option
def kinematics(case: str, pose: str | None, lengths: str | None, all_solutions: bool | None, as_json: bool) -> None:
    """Kinematics of the Stewart platform of CASE at a pose (--pose) or at leg lengths (--lengths);
    without either, what the case's analyses.kinematics says.

    Inverse: the leg lengths of the pose and the condition number of the leg Jacobian. Forward:
    the pose with those lengths by damped Newton from the case's initial pose (iterations,
    residual max|L - L_target| [m], converged). --all: every real pose, each polished by Newton.
    """
    from .. import api
    from ..io.results import dumps

    if pose is not None and lengths is not None:
        raise click.UsageError("give --pose or --lengths, not both")
    loaded = api.load_case(case)
    if all_solutions:
        progress("searching every forward solution (monodromy and homotopy continuation; may take tens of seconds)")
    result = api.kinematics(loaded, pose=_numbers(pose, 6, "--pose"), lengths=_numbers(lengths, 6, "--lengths"),
                            all_solutions=all_solutions)
    for note in result.notes:
        click.echo(f"mechsim: note: {note}", err=True)
    if as_json:
        click.echo(dumps(result.document(loaded.name)), nl=False)
        return
    click.echo(format_text(loaded.name, result))


def format_text(name: str, result) -> str:
    inverse, forward = result.inverse, result.forward
    pose = "the given pose" if result.given == "pose" else "the forward solution"
    lines = [f"{name}: Stewart platform kinematics",
             f"inverse (at {pose}): leg lengths [m] " + ", ".join(f"{x:.9g}" for x in inverse.lengths),
             f"  leg Jacobian condition number {inverse.condition:.4g}" + ("  (near a singularity)" if inverse.singular else ""),
             "forward (damped Newton from the initial pose): position [m] " + ", ".join(f"{x:.9g}" for x in forward.position)
             + "; orientation [rad] " + ", ".join(f"{x:.9g}" for x in forward.orientation),
             f"  {forward.iterations} iterations, residual {forward.residual:.3g} m, "
             + ("converged" if forward.converged else "NOT converged")]
    if result.solutions is not None:
        search = result.solutions
        lines.append(f"all real solutions: {len(search.solutions)} (of {search.complex_solutions} complex solutions found"
                     + ("" if search.complete else "; the search is INCOMPLETE") + f", {search.wall_time_s:.3g} s)")
        lines.append(f"  {'#':>3}  {'x [m]':>11} {'y [m]':>11} {'z [m]':>11}  {'rx [rad]':>10} {'ry [rad]':>10} {'rz [rad]':>10}  residual [m]")
        for k, s in enumerate(search.solutions, 1):
            lines.append(f"  {k:>3}  " + " ".join(f"{v:>11.6f}" for v in s.position) + "  "
                         + " ".join(f"{v:>10.6f}" for v in s.orientation) + f"  {s.residual:.2g}")
    return "\n".join(lines)
