"""``mechsim critical-speed``: hunting stability of a case's rail vehicle."""

from __future__ import annotations

import click

from .options import case_argument, json_option, progress


@click.command(name="critical-speed", epilog="""\b
Examples:
  mechsim critical-speed cases/rail_manchester_straight.yaml --linear-only
  mechsim critical-speed cases/rail_manchester_straight.yaml --json
""")
@case_argument
@click.option("--linear-only", is_flag=True, help="Skip the non-linear critical speed (simulations; minutes).")
@json_option
def critical_speed(case: str, linear_only: bool, as_json: bool) -> None:
    """Eigenvalues of the linearised vehicle of CASE over its speed range, the linear critical
    speed (least-damped eigenvalue's real part crosses zero, by root finding) and the hunting
    frequency there; unless --linear-only and if the case asks for it, the non-linear critical
    speed by bisection on the decay of a lateral disturbance."""
    from .. import api
    from ..io.results import dumps

    loaded = api.load_case(case)
    if not linear_only and loaded.analyses.critical_speed is not None and loaded.analyses.critical_speed.nonlinear:
        progress("non-linear critical speed: simulating the vehicle at each bisection speed (minutes)")
    result = api.critical_speed(loaded, nonlinear=False if linear_only else None)
    for note in result.notes + result.linear.notes + (result.nonlinear.notes if result.nonlinear is not None else ()):
        click.echo(f"mechsim: note: {note}", err=True)
    if as_json:
        click.echo(dumps(result.document(loaded.name)), nl=False)
        return
    click.echo(format_text(loaded.name, result))


def format_text(name: str, result) -> str:
    lin = result.linear
    lines = [f"{name}: hunting stability (equivalent conicity {lin.conicity:.4g} for linearisation)",
             f"speeds scanned: {lin.speeds[0]:g} .. {lin.speeds[-1]:g} m/s ({len(lin.speeds)} points)"]
    if lin.critical_speed is None:
        lines.append("linear critical speed: none in the range (" + "; ".join(lin.notes) + ")")
    else:
        lines.append(f"linear critical speed: {lin.critical_speed:.2f} m/s ({lin.critical_speed * 3.6:.1f} km/h), "
                     f"hunting frequency {lin.hunting_frequency:.3f} Hz")
    nl = result.nonlinear
    if nl is None:
        lines.append("non-linear critical speed: not computed")
    elif nl.critical_speed is None:
        lines.append("non-linear critical speed: not bracketed (" + "; ".join(nl.notes) + ")")
    else:
        lines.append(f"non-linear critical speed: {nl.critical_speed:.1f} m/s (bisection, disturbance "
                     f"{nl.disturbance * 1e3:g} mm, {len(nl.runs)} runs)")
    lines.append(f"  {'speed [m/s]':>11}  {'real [1/s]':>11}  {'freq [Hz]':>9}  {'damping ratio':>13}")
    step = max(1, len(lin.speeds) // 15)
    for v, s, z in list(zip(lin.speeds, lin.least_damped, lin.damping_ratios))[::step]:
        lines.append(f"  {v:>11.1f}  {s.real:>11.4f}  {abs(s.imag) / 6.283185307179586:>9.3f}  {z:>13.4f}")
    return "\n".join(lines)
