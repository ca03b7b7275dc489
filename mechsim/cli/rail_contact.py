"""``mechsim rail-contact``: contact geometry and equivalent conicity of a case's wheel/rail pair."""

from __future__ import annotations

from pathlib import Path

import click

from .options import case_argument, json_option, progress


@click.command(epilog="""\b
Examples:
  mechsim rail-contact cases/rail_contact_s1002_uic60.yaml
  mechsim rail-contact cases/rail_contact_s1002_uic60.yaml --entry inclination_1_20 --json
  mechsim rail-contact cases/rail_contact_en15302_e1.yaml -o output/en15302_e1
--json prints {"case", "conicity": {"amplitudes_mm", "tan_gamma_e"}, "delta_r": {"y_mm",
"delta_r_mm"}, "contact_points": [...]} of one entry (the first unless --entry names one).
-o DIR writes summary.json, the tables (CSV) and report.html of the contact-geometry analysis.
""")
@case_argument
@click.option("--entry", default=None, help="Entry of analyses.contact_geometry (by name): the one --json prints (default: the first) and the only one the text shows (default: all).")
@click.option("-o", "--output", "output_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Also write summary.json, the tables and report.html of this analysis to this folder.")
@json_option
def rail_contact(case: str, entry: str | None, output_dir: Path | None, as_json: bool) -> None:
    """Contact geometry of the wheel/rail pair of CASE (model type rail_contact): rolling-radius
    difference, contact angles and contact points vs lateral displacement, equivalent conicity
    tan(gamma_e) vs amplitude (EN 15302) and Klingel's wavelength.
    """
    from .. import api
    from ..errors import ArgumentError
    from ..io.results import dumps

    loaded = api.load_case(case)
    progress(f"{loaded.name}: contact geometry")
    result = api.rail_contact(loaded)
    names = list(result.entries)
    if entry is not None and entry not in result.entries:
        raise ArgumentError("--entry", f"no entry {entry!r}; entries: {', '.join(names)}")
    chosen = result.entries[entry or names[0]]
    if entry is None and len(names) > 1 and as_json:
        click.echo(f"mechsim: note: the case has {len(names)} contact-geometry entries ({', '.join(names)}); --json "
                   f"shows {names[0]} (choose with --entry)", err=True)
    if output_dir is not None:
        from ..pipeline import CaseResult

        document = api.write_outputs(CaseResult(case=loaded, system=None, results={"contact_geometry": result}), output_dir)
        progress(f"{loaded.name}: {document['status']}  report: {output_dir / 'report.html'}")
    if as_json:
        click.echo(dumps(chosen.document(loaded.name)), nl=False)
        return
    shown = [chosen] if entry is not None else list(result.entries.values())
    click.echo("\n\n".join(format_text(loaded.name, r) for r in shown))


def format_text(name: str, r) -> str:
    lines = [f"{name}: contact geometry, entry {r.name}", f"  {r.source}",
             f"  equivalent conicity ({'EN 15302 Annex B, Klingel' if r.method == 'klingel' else 'harmonic linearisation'}; "
             f"e = {r.half_contact_distance * 1e3:g} mm, r0 = {r.nominal_radius * 1e3:g} mm):",
             f"  {'A [mm]':>8}  {'tan(gamma_e)':>12}  {'wavelength [m]':>14}"]
    c = r.conicity
    for a, t, w in zip(c.amplitudes, c.tan_gamma_e, c.wavelengths):
        lines.append(f"  {a * 1e3:>8.3g}  {_n(t, 5):>12}  {_n(w, 5):>14}")
    lines.append(f"  at 3 mm: tan(gamma_e) = {_n(r.tan_gamma_e_3mm, 5)}, Klingel wavelength {_n(r.wavelength_3mm, 5)} m")
    if r.reference is not None:
        ref = r.reference
        outside = ref.outside_amplitudes
        lines.append(f"  reference {ref.file}: {int(ref.evaluated.sum())} amplitudes compared, largest deviation "
                     f"{_n(ref.largest_deviation, 3)}; "
                     + ("all inside the tolerance band" if ref.inside is not None and not outside.size else
                        "no band given" if ref.inside is None else
                        f"OUTSIDE the band at {', '.join(f'{a * 1e3:g}' for a in outside)} mm"))
    if r.contact_points:
        lines.append(f"  contact points:  {'y [mm]':>7} {'side':>5} {'touch':>5} {'gap [mm]':>8} {'wheel y [mm]':>12} "
                     f"{'rail y [mm]':>11} {'radius [mm]':>11} {'angle [rad]':>11}")
        for p in r.contact_points:
            lines.append(f"                   {p.y * 1e3:>7.3g} {p.side:>5} {'yes' if p.touching else 'no':>5} "
                         f"{p.gap * 1e3:>8.4f} {p.wheel_lateral * 1e3:>12.3f} {p.rail_lateral * 1e3:>11.3f} "
                         f"{p.rolling_radius * 1e3:>11.3f} {p.contact_angle:>11.5f}")
    for note in r.notes:
        lines.append(f"  note: {note}")
    return "\n".join(lines)


def _n(value, digits: int) -> str:
    import math

    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"
