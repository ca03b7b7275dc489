"""Figures of the identification section of the report (``mechsim identify``, ``analyses.identify``):
the fit on each record with its residual, and the correlation of the estimates.

Kept apart from :mod:`mechsim.report.figures` so the report layout can change around it; each
function takes the result objects of :mod:`mechsim.analysis.identify` and returns a Figure.
"""

from __future__ import annotations

import numpy as np

from .figures import COLOURS, MAX_HEIGHT, PIXELS_PER_INCH, WIDTH, envelope, free_figure

COLUMNS = int(WIDTH * PIXELS_PER_INCH)  # envelope columns: one per pixel of the printed width


def record_fit(record, method: str):
    """Measured and estimated over time with the residual below (IDIM-LS, output error), or the
    measured and fitted frequency response with its coherence (FRF)."""
    if np.iscomplexobj(record.measured):
        return _frequency_fit(record)
    channels = len(record.channels)
    figure = free_figure(WIDTH, 2.6 * channels + 0.6)
    axes = figure.subplots(2 * channels, 1, sharex=True, squeeze=False, height_ratios=[2.0, 1.0] * channels)
    estimated = "estimated (inverse model)" if method == "idim-ls" else "simulated"
    for i, (channel, unit) in enumerate(zip(record.channels, record.units)):
        top, bottom = axes[2 * i, 0], axes[2 * i + 1, 0]
        top.plot(*envelope(record.axis, record.measured[:, i], COLUMNS), color=COLOURS["measured"], linewidth=1.1, label="measured")
        top.plot(*envelope(record.axis, record.estimated[:, i], COLUMNS), color=COLOURS["simulated"], linewidth=0.9, linestyle="--",
                 label=estimated)
        top.set_ylabel(f"{channel} [{unit}]")
        top.legend(fontsize=7, loc="best")
        bottom.plot(*envelope(record.axis, record.residual[:, i], COLUMNS), color=COLOURS["limit"], linewidth=0.7)
        bottom.axhline(0.0, color="black", linewidth=0.6)
        bottom.set_ylabel(f"residual [{unit}]")
    axes[0, 0].set_title(f"{record.name} record: relative error {100 * record.relative_error:.4g} %")
    axes[-1, 0].set_xlabel(record.axis_label)
    return figure


def _frequency_fit(record):
    figure = free_figure(WIDTH, 6.0)
    magnitude, phase, coherence = figure.subplots(3, 1, sharex=True, height_ratios=(2.0, 1.3, 0.9))
    f = record.axis
    h, g = record.measured[:, 0], record.estimated[:, 0]
    unit = record.units[0]
    magnitude.loglog(f, np.abs(h), color=COLOURS["measured"], linewidth=1.1, label="measured (H1)")
    magnitude.loglog(f, np.abs(g), color=COLOURS["simulated"], linewidth=0.9, linestyle="--", label="fitted model")
    magnitude.loglog(f, np.abs(h - g), color=COLOURS["limit"], linewidth=0.7, label="|measured − fitted|")
    magnitude.set_ylabel(f"|{record.channels[0]}| [{unit}]")
    magnitude.legend(fontsize=7, loc="best")
    magnitude.set_title(f"{record.name} record: relative error {100 * record.relative_error:.4g} %")
    phase.semilogx(f, np.degrees(np.unwrap(np.angle(h))), color=COLOURS["measured"], linewidth=1.1)
    phase.semilogx(f, np.degrees(np.unwrap(np.angle(g))), color=COLOURS["simulated"], linewidth=0.9, linestyle="--")
    phase.set_ylabel("phase [deg]")
    if record.coherence is not None:
        coherence.semilogx(f, record.coherence, color=COLOURS["reference"], linewidth=0.9)
    coherence.set_ylabel("coherence [-]")
    coherence.set_ylim(0.0, 1.05)
    coherence.set_xlabel(record.axis_label)
    return figure


def correlation_map(result):
    """The correlation matrix of the estimates as a heat map, each cell labelled."""
    correlation = result.correlation
    n = correlation.shape[0]
    size = min(WIDTH - 1.2, 2.2 + 0.55 * n)
    figure = free_figure(size + 1.2, size)
    axis = figure.subplots()
    image = axis.imshow(correlation, vmin=-1.0, vmax=1.0, cmap="RdBu_r")
    labels = [f"{i + 1}" for i in range(n)]
    axis.set_xticks(range(n), labels)
    axis.set_yticks(range(n), labels)
    axis.grid(False)
    for i in range(n):
        for j in range(n):
            value = correlation[i, j]
            text = f"{value:.2f}"
            axis.text(j, i, "0.00" if text == "-0.00" else text, ha="center", va="center", fontsize=7,
                      color="white" if abs(value) > 0.6 else "black")
    figure.colorbar(image, ax=axis, shrink=0.8, label="correlation [-]")
    axis.set_title("correlation of the estimates (numbers as in the parameter table)", fontsize=8)
    return figure


METHODS = {"idim-ls": "IDIM-LS", "output-error": "output error (DIDIM)", "frf": "FRF fit"}


def summary_rows(result) -> tuple[list[tuple[str, str]], str]:
    """The report summary's rows of an identification (each estimate with its standard deviation
    and unit, the fit on each record) and its conclusion (the notes, counted)."""
    from . import formats as f

    rows = [(p.path, f"{f.num(p.value, 7)} ± {f.num(p.std, 3)} {p.unit} ({f.percent(p.relative_std_percent / 100)} %)")
            for p in result.parameters]
    for fit in (result.estimation, result.validation):
        if fit is not None:
            text = f"relative error {f.percent(fit.relative_error, 4)} %"
            if fit.initial_relative_error is not None:
                text += f" ({f.percent(fit.initial_relative_error, 4)} % with the start values)"
            rows.append((f"{fit.name} record", text))
    conclusion = f"{METHODS[result.method]}, condition number {f.num(result.condition_number, 5)}."
    if result.notes:
        conclusion += f" {f.plural(len(result.notes), 'note')} on the statistics in the section."
    return rows, conclusion


def identification_figures(result) -> dict:
    """Every figure of the identification section keyed by name (the report serialises them)."""
    out = {"identify_estimation": record_fit(result.estimation, result.method)}
    if result.validation is not None:
        out["identify_validation"] = record_fit(result.validation, result.method)
    if len(result.parameters) > 1:
        out["identify_correlation"] = correlation_map(result)
    return out
