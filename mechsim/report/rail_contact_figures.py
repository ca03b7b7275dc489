"""Figures of the contact-geometry section of the report (``analyses.contact_geometry``,
``mechsim rail-contact``): the profiles with their contact points, the rolling-radius difference
and contact angles vs lateral displacement, the equivalent conicity vs amplitude with a
reference's tolerance band.

Each function takes a :class:`~mechsim.rail.contact_case.ContactGeometryResult` and returns a
fixed-layout Figure (:class:`~mechsim.report.figures.Layout`, within the print area); every
number drawn is read from the result.
"""

from __future__ import annotations

import numpy as np

from .figures import COLOURS, MODE_COLOURS, Layout, _handles

#: vertical gap (m) between the wheel and the rail drawn in the profile figure, so that the
#: lines joining the contact points on both can be seen
SEPARATION = 0.008


def profile_contacts(result):
    """The wheel profile above the rail surface (left side, centred wheelset, drawn SEPARATION
    apart) and, for each listed lateral displacement, a line from the contact point on the wheel
    to the one on the rail (the touching point solid, other minima dotted)."""
    ys = sorted({p.y for p in result.contact_points})
    labels = [f"y = {y * 1e3:g} mm" for y in ys]
    layout = Layout([3.4], legend=["wheel (raised by 8 mm)", "rail"] + labels, titled=(0,), legend_columns=4)
    axis = layout.axes[0]
    wheel, rail = result.wheel_outline, result.rail_outline
    axis.plot(wheel[:, 0] * 1e3, (wheel[:, 1] + SEPARATION) * 1e3, color=COLOURS["full"], linewidth=1.2,
              label="wheel (raised by 8 mm)")
    axis.plot(rail[:, 0] * 1e3, rail[:, 1] * 1e3, color=COLOURS["measured"], linewidth=1.2, label="rail")
    tape = result.half_contact_distance
    for colour, y, label in zip(MODE_COLOURS * 3, ys, labels):
        for p in (p for p in result.contact_points if p.y == y and p.side == "left"):
            wx, wz = p.wheel_lateral * 1e3, (SEPARATION - p.wheel_depth) * 1e3
            rx, rz = (p.track_lateral - tape) * 1e3, p.track_height * 1e3
            axis.plot([wx, rx], [wz, rz], color=colour, linewidth=1.0, linestyle="-" if p.touching else ":",
                      marker="o", markersize=3, label=label if p.touching else None)
    lo = min(wheel[:, 0].min(), rail[:, 0].min()) * 1e3
    hi = max(wheel[:, 0].max(), rail[:, 0].max()) * 1e3
    axis.set_xlim(max(lo, -75.0), min(hi, 45.0))
    axis.set_ylim(-25.0, 40.0)
    axis.set_xlabel("lateral position from the tape circle of the centred wheel, outward [mm]")
    axis.set_ylabel("height above the top of rail [mm]")
    axis.set_title(f"{result.name}: contact points on the left wheel and rail (wheelset displaced y to the left)")
    layout.legend(*_handles([axis]))
    return layout.figure


def delta_r_and_angles(result):
    """Rolling-radius difference vs lateral displacement; below it (from profiles) the contact
    angles of both wheels' touching points and the roll coefficient."""
    profiles = not result.from_table
    labels = ["Δr = r_left − r_right"] + (["left wheel", "right wheel"] if profiles else [])
    layout = Layout([2.3, 1.9] if profiles else [2.6], legend=labels, titled=(0,))
    top = layout.axes[0] if profiles else layout.axes[0]
    y = result.y * 1e3
    top.plot(y, result.delta_r * 1e3, color=COLOURS["full"], linewidth=1.1, label=labels[0])
    top.axhline(0.0, color="black", linewidth=0.6)
    top.set_ylabel("Δr [mm]")
    top.set_title(f"{result.name}: rolling-radius difference" + (" and contact angles" if profiles else "")
                  + " vs lateral displacement")
    axes = [top]
    if profiles:
        bottom = layout.axes[1]
        for colour, side, i in ((COLOURS["full"], "left wheel", 0), (COLOURS["reduced"], "right wheel", 1)):
            bottom.plot(y, result.contact_angle[i], color=colour, linewidth=1.0, label=side)
        bottom.set_ylabel("contact angle γ [rad]")
        bottom.set_xlabel("lateral displacement of the wheelset y (to the left) [mm]")
        top.tick_params(labelbottom=False)
        axes.append(bottom)
    else:
        top.set_xlabel("lateral displacement of the wheelset y (to the left) [mm]")
    layout.legend(*_handles(axes))
    return layout.figure


def conicity(result):
    """Equivalent conicity vs amplitude (and, with a reference, the reference and its tolerance
    band, the computed values at its amplitudes marked); below it Klingel's wavelength."""
    ref = result.reference
    band = ref is not None and ref.lower is not None and ref.upper is not None
    labels = ["tan γe (computed)"]
    if ref is not None:
        labels += ["reference", "computed at the reference's amplitudes"] + (["tolerance band"] if band else [])
    labels += ["Klingel wavelength"]
    layout = Layout([2.4, 1.6], legend=labels, titled=(0,))
    top, bottom = layout.axes
    c = result.conicity
    a = c.amplitudes * 1e3
    top.plot(a, c.tan_gamma_e, color=COLOURS["full"], linewidth=1.2, marker="o", markersize=3, label=labels[0])
    if ref is not None:
        ra = ref.amplitudes * 1e3
        if band:
            top.fill_between(ra, ref.lower, ref.upper, color=COLOURS["reference"], alpha=0.15, linewidth=0,
                             label="tolerance band")
        top.plot(ra, ref.reference, color=COLOURS["reference"], linewidth=1.0, linestyle="--", label="reference")
        top.plot(ra, ref.computed, linestyle="none", marker="x", markersize=3.5, color=COLOURS["reduced"],
                 label="computed at the reference's amplitudes")
        outside = ref.inside is not None and ~ref.inside & ref.evaluated
        if band and np.any(outside):
            top.plot(ra[outside], ref.computed[outside], linestyle="none", marker="o", markersize=6, markerfacecolor="none",
                     color=COLOURS["limit"])
    top.set_ylabel("tan γe [-]")
    top.set_ylim(bottom=0.0)
    top.set_title(f"{result.name}: equivalent conicity ({'EN 15302 Annex B' if result.method == 'klingel' else 'harmonic'})"
                  " vs amplitude")
    top.tick_params(labelbottom=False)
    bottom.plot(a, c.wavelengths, color=COLOURS["simulated"], linewidth=1.0, marker="o", markersize=3,
                label="Klingel wavelength")
    bottom.set_ylabel("wavelength [m]")
    bottom.set_xlabel("amplitude A (half the peak-to-peak lateral motion) [mm]")
    xs = [a] + ([ref.amplitudes * 1e3] if ref is not None else [])
    lo, hi = min(float(x.min()) for x in xs), max(float(x.max()) for x in xs)
    for axis in (top, bottom):
        axis.set_xlim(0.0, hi + 0.05 * (hi - lo + 1e-9))
    layout.legend(*_handles([top, bottom]))
    return layout.figure


def contact_geometry_figures(result) -> dict:
    """The figures of one entry, by name."""
    out = {}
    if not result.from_table and result.contact_points:
        out["profiles"] = profile_contacts(result)
    out["delta_r"] = delta_r_and_angles(result)
    out["conicity"] = conicity(result)
    return out
