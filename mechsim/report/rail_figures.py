"""Figures of the rail-vehicle section of the report (``analyses.critical_speed``): the root locus
of the linearised vehicle over speed, the least-damped mode's damping ratio and frequency vs
speed with the critical speeds marked, and the non-linear runs (bifurcation points)."""

from __future__ import annotations

import numpy as np

from .figures import COLOURS, WIDTH, free_figure


def root_locus(result, max_frequency_hz: float = 20.0):
    """Eigenvalues with ``imag >= 0`` at every scanned speed (colour: speed), up to ``max_frequency_hz``."""
    lin = result.linear
    figure = free_figure(WIDTH, 4.2)
    axis = figure.subplots()
    speeds = np.repeat(lin.speeds, lin.eigenvalues.shape[1])
    s = lin.eigenvalues.ravel()
    keep = (s.imag >= 0) & (s.imag / (2 * np.pi) <= max_frequency_hz) & (s.real > -40.0)
    points = axis.scatter(s.real[keep], s.imag[keep] / (2 * np.pi), c=speeds[keep], s=5, cmap="viridis")
    figure.colorbar(points, ax=axis, label="speed [m/s]")
    if lin.critical_eigenvalue is not None:
        c = lin.critical_eigenvalue
        axis.plot([c.real], [abs(c.imag) / (2 * np.pi)], marker="o", markerfacecolor="none", color=COLOURS["limit"],
                  markersize=9, label=f"critical: {lin.critical_speed:.1f} m/s, {lin.hunting_frequency:.2f} Hz")
        axis.legend(fontsize=7, loc="best")
    axis.axvline(0.0, color="black", linewidth=0.6)
    axis.set_xlabel("real part [1/s]")
    axis.set_ylabel("frequency [Hz]")
    axis.set_title(f"root locus, {lin.speeds[0]:g} to {lin.speeds[-1]:g} m/s (equivalent conicity {lin.conicity:.3g}; "
                   "real parts below -40 1/s not shown)", fontsize=8)
    return figure


def damping_vs_speed(result):
    """Damping ratio and frequency of the least-damped eigenvalue vs speed, critical speeds marked."""
    lin = result.linear
    figure = free_figure(WIDTH, 4.6)
    zeta_axis, freq_axis = figure.subplots(2, 1, sharex=True)
    zeta_axis.plot(lin.speeds, lin.damping_ratios, color=COLOURS["simulated"], linewidth=1.1, marker=".",
                   label="least-damped eigenvalue")
    zeta_axis.axhline(0.0, color="black", linewidth=0.6)
    freq_axis.plot(lin.speeds, np.abs(lin.least_damped.imag) / (2 * np.pi), color=COLOURS["simulated"], linewidth=1.1,
                   marker=".")
    if lin.critical_speed is not None:
        for axis in (zeta_axis, freq_axis):
            axis.axvline(lin.critical_speed, color=COLOURS["limit"], linewidth=0.9, linestyle="--",
                         label=f"linear critical speed {lin.critical_speed:.1f} m/s" if axis is zeta_axis else None)
    nl = result.nonlinear
    if nl is not None and nl.critical_speed is not None:
        zeta_axis.axvline(nl.critical_speed, color=COLOURS["reference"], linewidth=0.9, linestyle=":",
                          label=f"non-linear critical speed {nl.critical_speed:.1f} m/s")
    zeta_axis.set_ylabel("damping ratio [-]")
    zeta_axis.legend(fontsize=7, loc="best")
    freq_axis.set_ylabel("frequency [Hz]")
    freq_axis.set_xlabel("speed [m/s]")
    return figure


def bifurcation_points(result):
    """Lateral oscillation amplitude in the last second of each non-linear run vs speed, and the
    continuation's limit-cycle amplitudes (the bifurcation diagram)."""
    nl = result.nonlinear
    figure = free_figure(WIDTH, 3.2)
    axis = figure.subplots()
    speeds, amplitudes = nl.bifurcation()
    unstable = np.array([r.unstable for r in sorted(nl.runs, key=lambda r: r.speed)])
    axis.plot(speeds[unstable], 1e3 * amplitudes[unstable], "o", color=COLOURS["limit"], label="sustained (unstable)")
    axis.plot(speeds[~unstable], 1e3 * amplitudes[~unstable], "o", color=COLOURS["simulated"], label="decaying (stable)")
    if nl.critical_speed is not None:
        axis.axvline(nl.critical_speed, color=COLOURS["reference"], linestyle=":", linewidth=0.9,
                     label=f"non-linear critical speed {nl.critical_speed:.1f} m/s")
    diagram = result.bifurcation
    if diagram is not None:
        axis.plot(diagram.speeds, 1e3 * diagram.amplitudes, "-", marker=".", color=COLOURS["full"], linewidth=1.0,
                  label="continuation from the highest speed down" + (
                      f" (ends at {diagram.critical_speed:.1f} m/s)" if diagram.critical_speed is not None else ""))
    axis.set_xlabel("speed [m/s]")
    axis.set_ylabel("amplitude, last 1 s [mm]")
    axis.set_title(f"bifurcation diagram: bisection runs from a {nl.disturbance * 1e3:g} mm disturbance of the leading "
                   "wheelset, and the continuation", fontsize=8)
    axis.legend(fontsize=7, loc="best")
    return figure


def curving_histories(result, max_runs_per_panel: int = 12):
    """Leading wheelset's lateral displacement vs time of the curving runs, one panel per radius."""
    runs = list(result.runs.values())
    radii = sorted({r.radius for r in runs})
    figure = free_figure(WIDTH, 2.3 * len(radii) + 0.6)
    axes = figure.subplots(len(radii), 1, sharex=True, squeeze=False)[:, 0]
    styles = ["-", "--", ":", "-."]
    for axis, radius in zip(axes, radii):
        chosen = [r for r in runs if r.radius == radius][:max_runs_per_panel]
        for k, r in enumerate(chosen):
            axis.plot(r.time, 1e3 * r.lateral[:, 0], linewidth=0.8, linestyle=styles[(k // 10) % 4], label=r.name)
        axis.set_ylabel("y [mm]")
        axis.set_title(f"R = {radius:g} m: {chosen[0].wheelsets[0]} lateral displacement", fontsize=8)
        axis.legend(fontsize=5, loc="lower left", ncol=3)
    axes[-1].set_xlabel("time [s]")
    return figure
