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
