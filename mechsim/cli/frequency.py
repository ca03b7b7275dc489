"""``mechsim frequency``: margins and bandwidths of the control loops of a case."""

from __future__ import annotations

import click

from .options import case_argument, json_option


@click.command(epilog="""\b
Examples:
  mechsim frequency cases/sicomat_5m4s_axis.yaml
  mechsim frequency cases/sicomat_5m4s_axis.yaml --loop speed --json
""")
@case_argument
@click.option("--loop", "loops", type=click.Choice(["speed", "position"]), multiple=True,
              help="Loop to analyse (repeatable; default: both).")
@json_option
def frequency(case: str, loops: tuple[str, ...], as_json: bool) -> None:
    """Phase, gain and delay margins, crossover frequencies, closed-loop bandwidth and resonance
    peak, and step characteristics of the sampled speed and position loops of CASE."""
    from .. import api
    from ..io.results import dumps

    loaded = api.load_case(case)
    result = api.frequency_analysis(loaded, loops=loops or None)
    if as_json:
        click.echo(dumps({"case": loaded.name, **result.to_dict()}), nl=False)
        return
    click.echo(f"{loaded.name}: {result.method}")
    for name, loop in result.loops.items():
        m = loop.margins
        def num(x, fmt):
            return "-" if x is None else format(x, fmt)
        click.echo(f"  {name} loop: {'stable' if loop.stable else 'UNSTABLE'}; phase margin {num(m.phase_margin_deg, '.2f')} deg at "
                   f"{num(m.crossover_rad_s, '.5g')} rad/s; gain margin {num(m.gain_margin_db, '.2f')} dB at "
                   f"{num(m.phase_crossover_rad_s, '.5g')} rad/s; delay margin {num(m.delay_margin_s, '.4g')} s")
        click.echo(f"    closed loop: bandwidth (-3 dB) {num(loop.bandwidth_rad_s, '.5g')} rad/s, resonance peak "
                   f"{loop.resonance_peak_db:.2f} dB at {loop.resonance_rad_s:.5g} rad/s; step: overshoot "
                   f"{num(loop.step.overshoot_percent, '.2f')} %, rise {num(loop.step.rise_time_s, '.4g')} s, "
                   f"settling {num(loop.step.settling_time_s, '.4g')} s")
