"""Figures for reports: each function takes result objects and returns a matplotlib Figure.

Only the Agg backend is used (no screen needed). Figures are sized for an A4 page, carry axis
labels with units and legends, and use one colour per signal role across the report.
"""

from __future__ import annotations

import io

import numpy as np

COLOURS = {
    "full": "#1f4e79",
    "reduced": "#c55a11",
    "measured": "#404040",
    "simulated": "#1f77b4",
    "reference": "#2ca02c",
    "limit": "#b00020",
}
MODE_COLOURS = ["#1f4e79", "#c55a11", "#2e7d32", "#6a1b9a", "#00838f", "#ad1457", "#5d4037", "#37474f"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    plt.rcParams.update({
        "svg.hashsalt": "mechsim",  # stable element ids: identical runs give identical SVG
        "svg.fonttype": "path",
        "font.size": 9,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "figure.dpi": 100,
    })
    return plt


def to_svg(figure) -> str:
    """Serialise a figure to an SVG string without a creation date (reproducible reports)."""
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", bbox_inches="tight", metadata={"Date": None, "Creator": "mechsim"})
    _pyplot().close(figure)
    text = buffer.getvalue()
    start = text.find("<svg")
    return text[start:] if start >= 0 else text


def mode_shapes(modal, max_modes: int = 6):
    """Mode shapes (normalised to a peak of 1) over the degrees of freedom, one line per mode."""
    plt = _pyplot()
    flexible = [m for m in modal.modes if not m.rigid_body][:max_modes]
    rigid = [m for m in modal.modes if m.rigid_body][:2]
    shown = rigid + flexible
    figure, axis = plt.subplots(figsize=(7.0, 3.4))
    x = np.arange(len(modal.dof_names))
    for colour, mode in zip(MODE_COLOURS * 2, shown):
        peak = np.max(np.abs(mode.shape)) or 1.0
        label = f"mode {mode.number}: " + ("rigid body" if mode.rigid_body else f"{mode.frequency_hz:.4g} Hz")
        axis.plot(x, mode.shape / peak, marker="o", color=colour, label=label, linestyle="--" if mode.rigid_body else "-")
    axis.axhline(0.0, color="black", linewidth=0.6)
    axis.set_xticks(x, [f"{n}\n[{u}]" for n, u in zip(modal.dof_names, modal.dof_units)], fontsize=8)
    axis.set_xlabel("degree of freedom [unit of its coordinate]")
    axis.set_ylabel("normalised amplitude [-]")
    axis.set_ylim(-1.15, 1.15)
    axis.set_title("Undamped mode shapes (each scaled to a peak of 1)")
    axis.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    figure.tight_layout()
    return figure


RUN_STYLES = ["-", "--", ":", "-."]


def _panel(axis, runs, names, ylabel):
    plotted = False
    for style, run in zip(RUN_STYLES * 4, runs):
        for colour, name in zip(MODE_COLOURS * 2, names):
            if name in run.signals:
                label = name if len(runs) == 1 else f"{name} ({run.name})"
                axis.plot(run.time, run.signals[name].values, style, color=colour, linewidth=1.1, label=label)
                plotted = True
    axis.set_ylabel(ylabel)
    if plotted:
        axis.legend(fontsize=7, loc="best")
    return plotted


def time_histories(runs, panels):
    """Stacked time histories sharing the time axis; ``panels`` = [(signal names, y label), ...]."""
    plt = _pyplot()
    panels = [(names, label) for names, label in panels if any(n in r.signals for r in runs for n in names)]
    figure, axes = plt.subplots(len(panels), 1, figsize=(7.0, 1.9 * len(panels) + 0.6), sharex=True, squeeze=False)
    for axis, (names, label) in zip(axes[:, 0], panels):
        _panel(axis, runs, names, label)
    axes[-1, 0].set_xlabel("time [s]")
    figure.tight_layout()
    return figure


def simulation_panels(run) -> list[tuple[list[str], str]]:
    """Which signals to show, grouped by quantity, with units from the result."""
    def unit(name: str) -> str:
        return run.signals[name].unit if name in run.signals else ""

    panels = []
    if "position_reference" in run.signals:
        panels.append((["position_reference", "position_measured"], f"position [{unit('position_reference')}]"))
        panels.append((["position_error"], f"position error [{unit('position_error')}]"))
    if "speed_setpoint" in run.signals:
        panels.append((["speed_setpoint", "speed_measured"], f"speed [{unit('speed_measured')}]"))
    command = [n for n in ("command", "current_setpoint", "motor_voltage") if n in run.signals]
    if command:
        panels.append((command[:1], f"{command[0].replace('_', ' ')} [{unit(command[0])}]"))
    if "motor_current" in run.signals:
        panels.append((["motor_current"], "motor current [A]"))
    bodies = [n for n in run.signals if n.startswith("x:")]
    by_unit: dict[str, list[str]] = {}
    for name in bodies:
        by_unit.setdefault(unit(name), []).append(name)
    for body_unit, names in by_unit.items():
        panels.append((names[:8], f"body position [{body_unit}]"))
    return panels


def torque_speed_curves(curves):
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(6.5, 3.6))
    styles = {model: style for model, style in zip(curves.speed_by_model, RUN_STYLES)}
    for colour, (index, voltage) in zip(MODE_COLOURS, enumerate(curves.voltages)):
        for model, speeds in curves.speed_by_model.items():
            axis.plot(curves.torque, speeds[index] * 60 / (2 * np.pi), styles[model], color=colour,
                      label=f"{voltage:g} V, {model.replace('_', ' ')}")
    axis.set_xlabel("torque [N*m]")
    axis.set_ylabel("speed [rpm]")
    axis.set_ylim(bottom=0)
    axis.set_title("Static torque-speed characteristic")
    axis.legend(fontsize=7)
    figure.tight_layout()
    return figure
