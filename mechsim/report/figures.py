"""Figures for reports: each function takes result objects and returns a matplotlib Figure.

The figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot, no GUI
backend) with a fixed layout in inches: every figure is at most :data:`WIDTH` wide and
:data:`MAX_HEIGHT` tall, so it fits the printed page's content area as drawn; stacked
quantities that would be taller are split into several figures by the caller. A fixed layout
is what makes the figures cheap: constrained layout measured every tick label and text of the
figure again and again (60 % of ``mechsim run`` of the 5M4S axis went into drawing 8 figures).

Legends sit in a band above the axes, never on the data, and every margin label (PM, GM,
overshoot) is in a legend entry, so labels of overlaid curves cannot print on top of each other.

Plot ranges come from the content: Bode diagrams span a decade below the lowest feature (first
mode, crossover) to a decade above the highest (bandwidth, phase crossover, last kept mode),
magnitudes are shown down to :data:`DB_FLOOR` below the peak, closed-loop steps over a few
settling times. Dense traces are reduced to the first, last, smallest and largest sample of each
pixel column (:func:`envelope`), which draws the same picture to within one pixel at
:data:`PIXELS_PER_INCH`.
"""

from __future__ import annotations

import io
import math

import numpy as np

from . import formats

COLOURS = {
    "full": "#1f4e79",
    "reduced": "#c55a11",
    "measured": "#404040",
    "simulated": "#1f77b4",
    "reference": "#2ca02c",
    "limit": "#b00020",
}
MODE_COLOURS = ["#1f4e79", "#c55a11", "#2e7d32", "#6a1b9a", "#00838f", "#ad1457", "#5d4037", "#37474f"]
RUN_STYLES = ["-", "--", ":", "-."]

WIDTH = 6.8  # in; the A4 content area is 180 mm = 7.09 in wide
MAX_HEIGHT = 8.6  # in; the content area is 261 mm = 10.3 in tall, less the caption and a heading
LEFT, RIGHT, BOTTOM = 0.85, 0.2, 0.5  # in: room for tick labels and the axis label
TITLE = 0.3  # in above an axes with a title
GAP = 0.25  # in between axes that share the time/frequency axis (no tick labels between them)
LEGEND_ROW = 0.19  # in per row of a legend band
PIXELS_PER_INCH = 150  # resolution an envelope is exact at (1.5 CSS pixels a pixel: a sharp screen)
DB_FLOOR = 100.0  # dB below the peak shown in magnitude plots
SETTLING_SPAN = 4.0  # closed-loop steps are shown over this many settling times
DETAIL_MARKERS = 120  # at most this many measured samples get a dot in a comparison's detail
_ready = False


def _setup() -> None:
    global _ready
    if _ready:
        return
    import matplotlib

    matplotlib.rcParams.update({
        "svg.hashsalt": "mechsim",  # stable element ids: identical runs give identical SVG
        "svg.fonttype": "none",  # text stays text: 5x faster to write and smaller files
        "font.size": 8.5,
        "axes.titlesize": 8.5,
        "legend.fontsize": 7.5,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "figure.dpi": 100,
        "path.simplify": True,
    })
    _ready = True


class Layout:
    """A figure of axes stacked in rows (and columns) with fixed margins in inches.

    ``rows``: the height of each row's axes [in]; ``titled``: rows whose axes have a title above
    them; ``legend``: the labels of the legend band at the top of the figure (its rows and
    columns follow from their widths).
    """

    def __init__(self, rows: list[float], *, titled: tuple[int, ...] = (), legend: list[str] = (), columns: int = 1,
                 width: float = WIDTH, right: float = RIGHT, shared: bool = True, wspace: float = 0.9,
                 tight: tuple[int, ...] | None = None, legend_columns: int = 3):
        from matplotlib.figure import Figure

        _setup()
        # the legend band: as many columns (at most legend_columns) as the labels' widths allow;
        # in one column, a label wider than the figure is wrapped onto more lines
        available = (width - LEFT - 0.1) * 72
        self.legend_columns = _legend_columns(list(legend), available, legend_columns) if legend else 1
        self.wrapped = {label: _wrap(label, available) for label in legend} if self.legend_columns == 1 else {}
        legend_rows = (sum(text.count("\n") + 1 for text in self.wrapped.values()) if self.wrapped
                       else -(-len(legend) // self.legend_columns) if legend else 0)
        # a tight row shares the x axis with the row above (no tick labels between them)
        tight = tuple(range(1, len(rows))) if tight is None and shared else (tight or ())
        gaps = [(GAP if i in tight else 0.55) + (TITLE if i in titled else 0.0) for i in range(1, len(rows))]
        top = (TITLE if 0 in titled else 0.1) + legend_rows * LEGEND_ROW + (0.08 if legend_rows else 0.0)
        height = top + sum(rows) + sum(gaps) + BOTTOM
        if height > MAX_HEIGHT + 1e-9:
            raise ValueError(f"figure of {height:.1f} in is taller than a page's {MAX_HEIGHT} in: split it")
        self.figure = Figure(figsize=(width, height))
        self.width, self.height, self.top = width, height, top
        self.axes = []
        y = height - top
        left = LEFT
        column_width = (width - LEFT - right - (columns - 1) * wspace) / columns
        for i, h in enumerate(rows):
            if i:
                y -= gaps[i - 1]
            row = []
            for c in range(columns):
                x0 = left + c * (column_width + wspace)
                row.append(self.figure.add_axes((x0 / width, (y - h) / height, column_width / width, h / height)))
            self.axes.append(row if columns > 1 else row[0])
            y -= h
        self.axes_width = column_width

    def legend(self, handles, labels) -> None:
        """The legend band above the axes, in the columns chosen for the labels given at creation."""
        if not handles:
            return
        labels = [self.wrapped.get(label, label) for label in labels]
        self.figure.legend(handles, labels, loc="upper left", ncols=self.legend_columns, frameon=False,
                           bbox_to_anchor=(LEFT / self.width, 1 - 0.04 / self.height), borderaxespad=0.0,
                           handlelength=2.2, columnspacing=1.2)


def free_figure(width: float, height: float):
    """A figure whose axes matplotlib's constrained layout places (3-D views, colour bars, grids
    of panels), in the report's style; at most the print area's size."""
    from matplotlib.figure import Figure

    _setup()
    return Figure(figsize=(min(width, WIDTH), min(height, MAX_HEIGHT)), layout="constrained")


LEGEND_SIZE = 7.5  # pt (rcParams legend.fontsize)


def _text_width(text: str) -> float:
    """Width of a legend label [pt], from the font's metrics."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import text_to_path

    return text_to_path.get_text_width_height_descent(text, FontProperties(size=LEGEND_SIZE), ismath=False)[0]


def _wrap(label: str, available_pt: float) -> str:
    """``label`` broken at spaces into lines that fit ``available_pt`` beside the legend handle."""
    room = available_pt - 3.0 * LEGEND_SIZE
    lines: list[str] = []
    for word in label.split(" "):
        if lines and _text_width(f"{lines[-1]} {word}") <= room:
            lines[-1] = f"{lines[-1]} {word}"
        else:
            lines.append(word)
    return "\n".join(lines)


def _legend_columns(labels: list[str], available_pt: float, most: int) -> int:
    """The most columns (up to ``most``) in which the legend entries fit ``available_pt``;
    matplotlib fills the columns top to bottom. Widths from the font's metrics."""
    entry = [_text_width(label) + 3.0 * LEGEND_SIZE for label in labels]
    for columns in range(min(most, len(labels)), 1, -1):
        per_column = -(-len(labels) // columns)
        widths = [max(entry[c * per_column:(c + 1) * per_column], default=0.0) for c in range(columns)]
        if sum(widths) + 1.2 * LEGEND_SIZE * (columns - 1) <= available_pt:
            return columns
    return 1


def to_svg(figure) -> str:
    """Serialise a figure to an SVG string without a creation date (reproducible reports)."""
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", metadata={"Date": None, "Creator": "mechsim"})
    text = buffer.getvalue()
    start = text.find("<svg")
    return text[start:] if start >= 0 else text


def envelope(x: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) reduced to the first, last, smallest and largest sample of each of ``columns``
    equal columns of the x range, in their order (M4 aggregation: Jugel, Jerzak, Hackenbroich,
    Markl, "M4: a visualization-oriented time series data aggregation", PVLDB 7(10), 2014).

    Every extreme of every column is kept, so no peak is lost; drawn on an axis ``columns``
    pixels wide, the reduced line lies within one pixel of the full one everywhere (Agg without
    antialiasing, 40,000 samples: 5-10 % of the line's pixels move, none by more than one pixel;
    tests/test_report_content.py). ``x`` must be increasing; traces with NaN or too few samples
    to gain are returned as they are.
    """
    n = y.size
    if n <= 4 * columns or n < 2 or not np.all(np.isfinite(y)):
        return x, y
    span = float(x[-1] - x[0])
    if not span > 0:
        return x, y
    column = np.minimum(((x - x[0]) * (columns / span)).astype(np.int64), columns - 1)
    starts = np.flatnonzero(np.r_[True, column[1:] != column[:-1]])
    ends = np.r_[starts[1:], n] - 1
    index = np.arange(n)
    segment = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, n]))
    low = np.minimum.reduceat(np.where(y == np.minimum.reduceat(y, starts)[segment], index, n), starts)
    high = np.minimum.reduceat(np.where(y == np.maximum.reduceat(y, starts)[segment], index, n), starts)
    keep = np.unique(np.concatenate((starts, ends, low, high)))
    return x[keep], y[keep]


def _columns(layout: Layout) -> int:
    return max(100, int(layout.axes_width * PIXELS_PER_INCH))


def _handles(axes) -> tuple[list, list]:
    handles, labels, seen = [], [], set()
    for axis in axes:
        for handle, label in zip(*axis.get_legend_handles_labels()):
            if label not in seen:
                seen.add(label)
                handles.append(handle)
                labels.append(label)
    return handles, labels


# ------------------------------------------------------------------------------------ modal
MAX_LABELLED_DOFS = 16


def mode_shapes(modal, max_modes: int = 6):
    """Mode shapes (normalised to a peak of 1) over the degrees of freedom, one line per mode."""
    flexible = [m for m in modal.modes if not m.rigid_body][:max_modes]
    rigid = [m for m in modal.modes if m.rigid_body][:2]
    shown = rigid + flexible
    labels = [f"mode {mode.number}: " + ("rigid body" if mode.rigid_body else f"{formats.hz(mode.frequency_hz)} Hz") for mode in shown]
    layout = Layout([2.6], legend=labels, titled=(0,))
    axis = layout.axes[0]
    x = np.arange(len(modal.dof_names))
    dense = len(x) > MAX_LABELLED_DOFS
    for colour, mode, label in zip(MODE_COLOURS * 2, shown, labels):
        peak = np.max(np.abs(mode.shape)) or 1.0
        axis.plot(x, mode.shape / peak, marker=None if dense else "o", markersize=4, color=colour, label=label,
                  linestyle="--" if mode.rigid_body else "-", linewidth=1.1)
    axis.axhline(0.0, color="black", linewidth=0.6)
    if dense:
        axis.set_xlabel(f"degree of freedom (index of {len(x)})")
    else:
        axis.set_xticks(x, [f"{n} [{u}]" for n, u in zip(modal.dof_names, modal.dof_units)], fontsize=7.5)
        axis.set_xlabel("degree of freedom [unit of its coordinate]")
    axis.set_ylabel("normalised amplitude [-]")
    axis.set_ylim(-1.15, 1.15)
    axis.set_title("Undamped mode shapes, each scaled to a peak of 1" if not modal.damped_method or modal.rigid_body_modes
                   else "Mode shapes, each scaled to a peak of 1")
    layout.legend(*_handles([axis]))
    return layout.figure


# ------------------------------------------------------------------------------- simulation
def _panel(axis, runs, names, ylabel, columns, colours: dict[str, str]):
    for style, run in zip(RUN_STYLES * 4, runs):
        for name in names:
            if name in run.signals:
                colour = colours.setdefault(name, MODE_COLOURS[len(colours) % len(MODE_COLOURS)])
                axis.plot(*envelope(run.time, run.signals[name].values, columns), style, color=colour, linewidth=1.0)
    axis.set_ylabel(ylabel)


PANELS_PER_FIGURE = 4


def time_histories(runs, panels) -> list:
    """Stacked time histories sharing the time axis, at most PANELS_PER_FIGURE panels a figure;
    ``panels`` = [(signal names, y label), ...]. One colour per signal, one line style per run:
    the legend names each signal once and each run once."""
    from matplotlib.lines import Line2D

    panels = [(names, label) for names, label in panels if any(n in r.signals for r in runs for n in names)]
    out = []
    count = -(-len(panels) // PANELS_PER_FIGURE)
    per_figure = -(-len(panels) // count) if panels else 1  # 5 panels: 3 + 2, not 4 + 1
    for start in range(0, len(panels), per_figure):
        chunk = panels[start:start + per_figure]
        signals = list(dict.fromkeys(n for names, _ in chunk for n in names if any(n in r.signals for r in runs)))
        labels = signals + ([f"run {r.name}" for r in runs] if len(runs) > 1 else [])
        layout = Layout([1.55] * len(chunk), legend=labels)
        axes = layout.axes
        colours = {name: MODE_COLOURS[i % len(MODE_COLOURS)] for i, name in enumerate(signals)}
        for axis, (names, label) in zip(axes, chunk):
            _panel(axis, runs, names, label, _columns(layout), colours)
            if axis is not axes[-1]:
                axis.sharex(axes[-1])
                axis.tick_params(labelbottom=False)
        axes[-1].set_xlabel("time [s]")
        handles = [Line2D([], [], color=colours[name], linewidth=1.0) for name in signals]
        if len(runs) > 1:
            handles += [Line2D([], [], color="black", linestyle=style, linewidth=1.0) for style, _ in zip(RUN_STYLES * 4, runs)]
        layout.legend(handles, labels)
        out.append(layout.figure)
    return out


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
        panels.append((["motor_current"], f"motor current [{unit('motor_current')}]"))
    bodies = [n for n in run.signals if n.startswith("x:")]
    by_unit: dict[str, list[str]] = {}
    for name in bodies:
        by_unit.setdefault(unit(name), []).append(name)
    for body_unit, names in by_unit.items():
        panels.append((names[:8], f"body position [{body_unit}]"))
    if not panels:  # a model kind without bodies or a controller: its signals, grouped by unit
        for name, signal in run.signals.items():
            by_unit.setdefault(signal.unit, []).append(name)
        panels = [(names[:8], f"[{signal_unit}]" if signal_unit else "") for signal_unit, names in list(by_unit.items())[:6]]
    return panels


def torque_speed_curves(curves):
    labels = [f"{formats.num(voltage)} V, {model.replace('_', ' ')}" for voltage in curves.voltages for model in curves.speed_by_model]
    layout = Layout([3.0], legend=labels, titled=(0,))
    axis = layout.axes[0]
    styles = {model: style for model, style in zip(curves.speed_by_model, RUN_STYLES)}
    for colour, (index, voltage) in zip(MODE_COLOURS, enumerate(curves.voltages)):
        for model, speeds in curves.speed_by_model.items():
            axis.plot(curves.torque, speeds[index] * 60 / (2 * np.pi), styles[model], color=colour,
                      label=f"{formats.num(voltage)} V, {model.replace('_', ' ')}")
    axis.set_xlabel("torque [N*m]")
    axis.set_ylabel("speed [rpm]")
    axis.set_ylim(bottom=0)
    axis.set_title("Static torque-speed characteristic")
    layout.legend(*_handles([axis]))
    return layout.figure


# -------------------------------------------------------------------------------- reduction
def _pair_label(full, i: int, j: int) -> str:
    out_unit = full.output_units[i] if full.output_units else ""
    in_unit = full.input_units[j] if full.input_units else ""
    unit = f" [{out_unit}/{in_unit}]" if out_unit or in_unit else ""
    return f"{full.output_names[i]} / {full.input_names[j]}{unit}"


def pairs(full, limit: int = 4) -> tuple[list[tuple[int, int]], int]:
    """The input-output pairs the report draws (the first ``limit``) and how many there are."""
    every = [(i, j) for i in range(len(full.output_names)) for j in range(len(full.input_names))]
    return every[:limit], len(every)


def hankel_values(results):
    """Hankel singular values of the full model (the same for every balanced reduction of it)
    with each reduction's cut, its a-priori bound and its measured H∞ error."""
    hsv = results[0].hankel_singular_values
    labels = ["Hankel singular values"] + [f"{result.label}: cut after {result.cut}, bound 2·Σ tail {formats.num(result.error_bound, 4)}, "
                                           f"H∞ error {formats.num(result.hinf_error, 4)}" for result in results]
    layout = Layout([2.4], legend=labels, titled=(0,), legend_columns=2)
    axis = layout.axes[0]
    index = np.arange(1, len(hsv) + 1)
    floor = max(hsv.max() * 1e-17, 1e-300)
    axis.bar(index, np.maximum(hsv, floor), color="#9fb3c8", label="Hankel singular values")
    for colour, style, result, label in zip(MODE_COLOURS[1:] * 2, RUN_STYLES[1:] * 3, results, labels[1:]):
        axis.axvline(result.cut + 0.5, color=colour, linestyle=style, linewidth=1.2, label=label)
    axis.set_yscale("log")
    decade_ticks(axis, "y")
    axis.set_xlabel("index (stable part)")
    axis.set_ylabel("Hankel singular value [-]")
    axis.set_title("Hankel singular values of the full model and where each balanced reduction cuts")
    layout.legend(*_handles([axis]))
    return layout.figure


def _log_band(features_hz, available: tuple[float, float]) -> tuple[float, float]:
    """A decade below the lowest to a decade above the highest feature, inside ``available``."""
    values = [f for f in features_hz if f is not None and math.isfinite(f) and f > 0]
    lo, hi = available
    if not values:
        return lo, hi
    return max(lo, min(values) / 10), min(hi, max(values) * 10)


def _magnitude_db(values: np.ndarray) -> np.ndarray:
    return 20 * np.log10(np.maximum(np.abs(values), 1e-300))


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def decade_label(value: float, _position=None) -> str:
    """``10³`` for a decade tick, in plain Unicode: matplotlib's default ``$10^{3}$`` goes through
    its mathtext parser at every draw (a third of drawing a Bode grid, measured)."""
    if not value > 0:
        return ""
    exponent = math.log10(value)
    if abs(exponent - round(exponent)) > 1e-9:
        return ""
    return "10" + str(int(round(exponent))).translate(_SUPERSCRIPT)


def decade_ticks(axis, which: str = "x") -> None:
    """Decade ticks without minor ticks and with plain-text labels on a log axis."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    target = axis.xaxis if which == "x" else axis.yaxis
    target.set_major_locator(LogLocator(numticks=10))
    target.set_minor_locator(NullLocator())
    target.set_major_formatter(FuncFormatter(decade_label))


def _bode_axes(mag, phase, band: tuple[float, float], magnitude_label: str, title: str) -> None:
    """The shared frequency axis of a magnitude-over-phase pair: limits, labels, decade ticks."""
    mag.set_xlim(*band)
    phase.sharex(mag)
    mag.tick_params(labelbottom=False)
    mag.set_ylabel(magnitude_label)
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    mag.set_title(title)
    for axis in (mag, phase):
        decade_ticks(axis)


def _grid(count: int) -> tuple[int, int]:
    """(rows, columns) of a grid of ``count`` panels: one column for one panel, else two."""
    columns = 1 if count == 1 else 2
    return -(-count // columns), columns


def _reduction_label(result) -> str:
    return f"{result.label or result.method} ({result.order} states, H∞ error {formats.percent(result.hinf_error_relative)} %)"


def bode_comparison(results, chosen: list[tuple[int, int]]):
    """Magnitude over phase of each input-output pair (a grid of up to four): the full model
    (solid) and every reduction of it (dashed, one colour each), from a decade below the first
    full-model mode to a decade above the last kept mode or the largest error, magnitudes down
    to DB_FLOOR below the peak."""
    first = results[0]
    data = first.responses
    hz = data["omega"] / (2 * np.pi)
    full_modes = first.natural_frequencies_hz("full")
    features = [full_modes[0] if full_modes.size else None]
    for result in results:
        kept = result.natural_frequencies_hz("reduced")
        features += [kept[-1] if kept.size else None, result.hinf_error_frequency_hz]
    lo, hi = _log_band(features, (float(hz[0]), float(hz[-1])))
    grid_rows, columns = _grid(len(chosen))
    heights = [1.55 if columns > 1 else 2.1, 1.0 if columns > 1 else 1.5] * grid_rows
    labels = [f"full model ({first.full_order} states)"] + [_reduction_label(r) for r in results]
    layout = Layout(heights, columns=columns, legend=labels, legend_columns=2,
                    titled=tuple(range(0, len(heights), 2)), shared=False, tight=tuple(range(1, len(heights), 2)), wspace=0.85)
    rows = [row if columns > 1 else [row] for row in layout.axes]
    used = []
    for k in range(grid_rows * columns):
        mag, phase = rows[2 * (k // columns)][k % columns], rows[2 * (k // columns) + 1][k % columns]
        if k >= len(chosen):
            mag.remove()
            phase.remove()
            continue
        i, j = chosen[k]
        curves, masks = [], []
        lines = [(first, "full", COLOURS["full"], "-", f"full model ({first.full_order} states)", 1.4)]
        lines += [(r, "reduced", colour, style, _reduction_label(r), 1.0)
                  for r, colour, style in zip(results, MODE_COLOURS[1:] * 2, RUN_STYLES[1:] * 3)]
        for result, key, colour, style, label, width in lines:
            f = result.responses["omega"] / (2 * np.pi)
            inside = (f >= lo) & (f <= hi)
            g = result.responses[key][:, i, j]
            curves.append(_magnitude_db(g))
            masks.append(inside)
            mag.semilogx(f[inside], curves[-1][inside], style, color=colour, linewidth=width, label=label)
            phase.semilogx(f[inside], np.degrees(np.unwrap(np.angle(g)))[inside], style, color=colour, linewidth=width)
        peak = max(float(np.max(c[m])) for c, m in zip(curves, masks))
        low = max(min(float(np.min(c[m])) for c, m in zip(curves, masks)), peak - DB_FLOOR)
        mag.set_ylim(low - 0.05 * (peak - low) - 1, peak + 0.08 * (peak - low) + 1)
        _bode_axes(mag, phase, (lo, hi), "magnitude [dB]", _pair_label(first.full, i, j))
        used.append(mag)
    layout.legend(*_handles(used))
    return layout.figure


def step_comparison(results, chosen: list[tuple[int, int]]):
    """Unit-step responses of each input-output pair (a grid of up to four): the full model and
    every reduction of it, each on its own time grid."""
    grid_rows, columns = _grid(len(chosen))
    longest = max(results, key=lambda r: float(r.responses["time"][-1]))
    labels = [f"full model ({longest.full_order} states)"] + [_reduction_label(r) for r in results]
    layout = Layout([1.5] * grid_rows, columns=columns, legend=labels, legend_columns=2,
                    titled=tuple(range(grid_rows)), shared=False, wspace=0.85)
    cells = [axis for row in layout.axes for axis in (row if columns > 1 else [row])]
    for k, axis in enumerate(cells):
        if k >= len(chosen):
            axis.remove()
            continue
        i, j = chosen[k]
        data = longest.responses
        axis.plot(data["time"], data["step_full"][:, i, j], "-", color=COLOURS["full"], linewidth=1.4,
                  label=f"full model ({longest.full_order} states)")
        for result, colour, style in zip(results, MODE_COLOURS[1:] * 2, RUN_STYLES[1:] * 3):
            axis.plot(result.responses["time"], result.responses["step_reduced"][:, i, j], style, color=colour, linewidth=1.0,
                      label=_reduction_label(result))
        axis.set_ylabel("step response")
        axis.set_xlabel("time [s]")
        axis.set_title(_pair_label(longest.full, i, j) + ", unit step")
    layout.legend(*_handles(cells[:len(chosen)]))
    return layout.figure


# ------------------------------------------------------------------------------ control loops
def loop_names(loops: dict) -> list[str]:
    return sorted({a.name for a in loops.values()}, key=lambda n: 0 if n == "speed" else 1)


def margin_label(label: str, analysis) -> str:
    m = analysis.margins
    parts = []
    if m.phase_margin_deg is not None:
        parts.append(f"PM {formats.deg(m.phase_margin_deg)} deg at {formats.hz(formats.rad_s_to_hz(m.crossover_rad_s))} Hz")
    if m.gain_margin_db is not None:
        parts.append(f"GM {formats.db(m.gain_margin_db)} dB at {formats.hz(formats.rad_s_to_hz(m.phase_crossover_rad_s))} Hz")
    return f"{label}: " + (", ".join(parts) if parts else "no crossover")


def loop_bode(loops: dict, name: str, first_mode_hz: float | None = None):
    """Open-loop Bode diagram of one cascade loop (several labels overlay: initial and tuned),
    with the crossover (dotted) and the gain margin (a bar at the phase crossover) marked."""
    chosen = [(label, a) for label, a in loops.items() if a.name == name]
    features = [first_mode_hz]
    for _, a in chosen:
        features += [formats.rad_s_to_hz(v) for v in (a.margins.crossover_rad_s, a.margins.phase_crossover_rad_s, a.bandwidth_rad_s)]
    hz = chosen[0][1].omega / (2 * np.pi)
    lo, hi = _log_band(features, (float(hz[0]), float(hz[-1])))
    layout = Layout([2.1, 1.6], legend=[margin_label(label, a) for label, a in chosen], titled=(0,), legend_columns=1)
    mag, phase = layout.axes
    curves = []
    for (label, analysis), colour, style in zip(chosen, MODE_COLOURS, RUN_STYLES):
        f = analysis.omega / (2 * np.pi)
        inside = (f >= lo) & (f <= hi)
        values = analysis.open_loop
        curves.append((_magnitude_db(values), inside))
        mag.semilogx(f[inside], curves[-1][0][inside], style, color=colour, linewidth=1.1, label=margin_label(label, analysis))
        phase.semilogx(f[inside], np.degrees(np.unwrap(np.angle(values)))[inside], style, color=colour, linewidth=1.1)
        m = analysis.margins
        if m.crossover_rad_s:
            for axis in (mag, phase):
                axis.axvline(m.crossover_rad_s / (2 * np.pi), color=colour, linewidth=0.7, linestyle=":")
        if m.phase_crossover_rad_s and m.gain_margin_db is not None:
            mag.plot([m.phase_crossover_rad_s / (2 * np.pi)] * 2, [0, -m.gain_margin_db], color=colour, linewidth=1.6)
    peak = max(float(np.max(c[inside])) for c, inside in curves)
    low = max(min(float(np.min(c[inside])) for c, inside in curves), peak - DB_FLOOR)
    mag.set_ylim(min(low, -10.0) - 3, max(peak, 10.0) + 3)
    mag.axhline(0, color="black", linewidth=0.6)
    phase.axhline(-180, color="black", linewidth=0.6)
    _bode_axes(mag, phase, (lo, hi), "open-loop gain [dB]",
               f"{name} loop, open at the {'speed controller output' if name == 'speed' else 'speed set-point'}")
    layout.legend(*_handles([mag]))
    return layout.figure


def nichols(loops: dict):
    """Nichols charts (open-loop gain vs phase) with closed-loop M contours, as SICOMAT shows them."""
    names = loop_names(loops)
    layout = Layout([2.9], columns=len(names), legend=list(loops), titled=(0,), wspace=0.9, legend_columns=2)
    axes = layout.axes[0] if len(names) > 1 else [layout.axes[0]]
    phase_grid = np.linspace(-360, 0, 181)
    gain_grid = np.linspace(-40, 40, 161)
    pp, gg = np.meshgrid(np.radians(phase_grid), gain_grid)
    loop_gain = 10 ** (gg / 20) * np.exp(1j * pp)
    closed = 20 * np.log10(np.abs(loop_gain / (1 + loop_gain)))
    levels = [-12, -6, -3, -1, 0.5, 1, 2.3, 3, 6, 12]
    for axis, name in zip(axes, names):
        contours = axis.contour(phase_grid, gain_grid, closed, levels=levels, colors="#9e9e9e", linewidths=0.5)
        axis.clabel(contours, fmt="%g dB", fontsize=6)
        for (label, analysis), colour, style in zip(loops.items(), MODE_COLOURS, RUN_STYLES):
            if analysis.name != name:
                continue
            values = analysis.open_loop
            phase = np.degrees(np.unwrap(np.angle(values)))
            phase = phase - 360 * np.round((phase[len(phase) // 2] + 180) / 360)  # centre on the -180 deg axis
            axis.plot(phase, _magnitude_db(values), style, color=colour, linewidth=1.1, label=label)
        axis.plot([-180], [0], "x", color=COLOURS["limit"])
        axis.set_xlim(-360, 0)
        axis.set_ylim(-40, 40)
        axis.set_xlabel("open-loop phase [deg]")
        axis.set_ylabel("open-loop gain [dB]")
        axis.set_title(f"{name} loop, Nichols chart")
    layout.legend(*_handles(axes))
    return layout.figure


def step_label(label: str, analysis) -> str:
    info = analysis.step
    if info.unstable:
        return f"{label}: unstable"
    parts = []
    if info.overshoot_percent is not None:
        parts.append(f"overshoot {formats.overshoot(info.overshoot_percent)} %")
    if info.rise_time_s:
        parts.append(f"rise {formats.seconds(info.rise_time_s)} s")
    if info.settling_time_s:
        parts.append(f"settling {formats.seconds(info.settling_time_s)} s")
    return f"{label}: " + ", ".join(parts) if parts else label


def loop_steps(loops: dict):
    names = loop_names(loops)
    layout = Layout([1.7] * len(names), legend=[step_label(label, a) for label, a in loops.items()], titled=tuple(range(len(names))),
                    shared=False, legend_columns=1)
    axes = layout.axes if len(names) > 1 else [layout.axes[0]]
    for axis, name in zip(axes, names):
        chosen = [(label, a) for label, a in loops.items() if a.name == name]
        settled = [a.step.settling_time_s for _, a in chosen]
        end = max(float(a.step_time[-1]) for _, a in chosen)
        if all(s for s in settled):
            end = min(end, SETTLING_SPAN * max(settled))
        for (label, analysis), colour, style in zip(loops.items(), MODE_COLOURS, RUN_STYLES):
            if analysis.name != name:
                continue
            inside = analysis.step_time <= end
            axis.plot(analysis.step_time[inside], analysis.step_response[inside], style, color=colour, linewidth=1.1,
                      label=step_label(label, analysis))
        axis.axhline(1.0, color="black", linewidth=0.5)
        axis.set_xlim(0, end)
        axis.set_ylabel(f"{name} [per unit step]")
        axis.set_title(f"closed {name} loop, unit step of its set-point")
    axes[-1].set_xlabel("time [s]")
    layout.legend(*_handles(axes))
    return layout.figure


# ------------------------------------------------------------------------------- comparison
def comparison_signal(comparison, signal, detail: float = 0.5):
    """Measured and simulated signal overlaid (top), their residual (middle) and a detail of
    ``detail`` seconds around the largest error (bottom), where the full record hides it."""
    layout = Layout([1.9, 1.0, 1.45], legend=["measured", f"simulated ({comparison.run})"], titled=(0, 2), shared=False)
    top, middle, bottom = layout.axes
    columns = _columns(layout)
    measured_style = {"color": COLOURS["measured"], "linewidth": 1.1, "label": "measured"}
    simulated_style = {"color": COLOURS["simulated"], "linewidth": 1.0, "linestyle": "--", "label": f"simulated ({comparison.run})"}
    top.plot(*envelope(signal.time, signal.measured, columns), **measured_style)
    top.plot(*envelope(signal.time, signal.simulated, columns), **simulated_style)
    top.set_ylabel(f"{signal.name} [{signal.unit}]")
    relative = signal.metrics["relative_error"]
    top.set_title(f"{signal.name}: measured and simulated, relative error {formats.percent(relative, 4)} %")
    middle.plot(*envelope(signal.time, signal.residual, columns), color=COLOURS["limit"], linewidth=0.8)
    middle.axhline(0.0, color="black", linewidth=0.6)
    middle.set_ylabel(f"residual [{signal.unit}]")
    middle.set_xlabel("time [s]")
    middle.sharex(top)
    top.tick_params(labelbottom=False)
    worst = float(signal.time[int(np.argmax(np.abs(signal.residual)))])
    start = max(float(signal.time[0]), worst - detail / 2)
    stop = min(float(signal.time[-1]), start + detail)
    inside = (signal.time >= start) & (signal.time <= stop)
    few = int(np.sum(inside)) <= DETAIL_MARKERS  # each sample a dot while they can be told apart
    bottom.plot(signal.time[inside], signal.measured[inside], marker="." if few else None, markersize=2, **measured_style)
    bottom.plot(signal.time[inside], signal.simulated[inside], **simulated_style)
    bottom.set_ylabel(f"{signal.name} [{signal.unit}]")
    bottom.set_xlabel("time [s]")
    bottom.set_title(f"detail around the largest error (t = {formats.seconds(worst)} s)")
    top.axvspan(start, stop, color=COLOURS["reference"], alpha=0.15, linewidth=0)
    layout.legend(*_handles([top]))
    return layout.figure


def tube_plot(signal):
    """The tolerance tube around the measured signal, drawn relative to the measurement (the tube
    is often far narrower than the signal's range): edges minus measured, simulated minus measured,
    samples outside the tube marked."""
    outside = (signal.simulated < signal.tube_lower) | (signal.simulated > signal.tube_upper)
    labels = ["tube", "simulated − measured"] + ([f"outside ({formats.percent(np.mean(outside))} %)"] if np.any(outside) else [])
    layout = Layout([2.2], legend=labels, titled=(0,))
    axis = layout.axes[0]
    columns = _columns(layout)
    lower = signal.tube_lower - signal.measured
    upper = signal.tube_upper - signal.measured
    t_low, lower = envelope(signal.time, lower, columns)
    t_up, upper = envelope(signal.time, upper, columns)
    axis.fill_between(t_low, lower, np.interp(t_low, t_up, upper), color=COLOURS["reference"], alpha=0.25, linewidth=0, label="tube")
    axis.plot(*envelope(signal.time, -signal.residual, columns), color=COLOURS["simulated"], linewidth=0.9, label="simulated − measured")
    if np.any(outside):
        axis.plot(signal.time[outside], -signal.residual[outside], "x", color=COLOURS["limit"], markersize=3,
                  label=labels[2])
    axis.set_xlabel("time [s]")
    axis.set_ylabel(f"{signal.name} − measured [{signal.unit}]")
    axis.set_title(f"{signal.name}: tolerance tube")
    layout.legend(*_handles([axis]))
    return layout.figure


# --------------------------------------------------------------------------- 3-D multibody (issue 13)
# Self-contained: these figures read only the signals of a multibody run (SimulationResult) --
# the Stewart platform's joint points leg<i>:base_x|y|z and leg<i>:top_x|y|z, leg<i>:length|force,
# the joints' reactions <joint>:Fx|Fy|Fz, the drives' leg<i>:motor_current and leg<i>:position_error.

LEG_COLOURS = MODE_COLOURS[:6]
_MULTIBODY_COLUMNS = int(WIDTH * PIXELS_PER_INCH)  # envelope columns: one per printed pixel


def is_stewart_run(run) -> bool:
    return all(f"leg{i}:top_x" in run.signals for i in range(1, 7))


def is_multibody_run(run) -> bool:
    return is_stewart_run(run) or any(name.endswith(":dwx") for name in run.signals)  # a body's angular acceleration


def _stacked(run, panels, title: str):
    """Stacked panels sharing the time axis: ``panels`` = [(names, labels, y label), ...]."""
    panels = [(names, labels, ylabel) for names, labels, ylabel in panels if any(n in run.signals for n in names)]
    figure = free_figure(WIDTH, 1.8 * len(panels) + 0.6)
    axes = figure.subplots(len(panels), 1, sharex=True, squeeze=False)
    for axis, (names, labels, ylabel) in zip(axes[:, 0], panels):
        for colour, name, label in zip(MODE_COLOURS * 2, names, labels):
            if name in run.signals:
                axis.plot(*envelope(run.time, run.signals[name].values, _MULTIBODY_COLUMNS), color=colour, linewidth=1.0, label=label)
        axis.set_ylabel(ylabel, fontsize=8)
        axis.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))
    axes[0, 0].set_title(title, fontsize=9)
    axes[-1, 0].set_xlabel("time [s]")
    return figure


def platform_pose(run, body: str = "platform"):
    """Centre of mass and fixed-axis X-Y-Z angles of a body over time."""
    return _stacked(run, [([f"{body}:{a}" for a in "xyz"], list("xyz"), f"{body} centre of mass [m]"),
                          ([f"{body}:r{a}" for a in "xyz"], [f"r{a}" for a in "xyz"], f"{body} angles [rad]")],
                    f"Pose of the {body} (angles: fixed-axis X-Y-Z, A = Rz Ry Rx)")


def stewart_legs(run):
    """Leg lengths (base joint point to platform joint point) and axial leg forces (tension positive)."""
    legs = range(1, 7)
    return _stacked(run, [([f"leg{i}:length" for i in legs], [f"leg {i}" for i in legs], "leg length [m]"),
                          ([f"leg{i}:force" for i in legs], [f"leg {i}" for i in legs], "leg force [N] (tension +)")],
                    "Legs: lengths and axial forces")


def joint_reactions(run, joints: list[str], title: str):
    """Reaction force components of joints on their second bodies (global frame)."""
    return _stacked(run, [([f"{j}:F{a}" for j in joints], joints, f"F{a} [N]") for a in "xyz"], title)


def leg_drives(run):
    """Motor currents, tracking errors (stroke set-point minus stroke) and motor speeds of the leg drives."""
    legs = range(1, 7)
    labels = [f"leg {i}" for i in legs]
    return _stacked(run, [([f"leg{i}:motor_current" for i in legs], labels, "motor current [A]"),
                          ([f"leg{i}:tracking_error" for i in legs], labels, "tracking error [m]"),
                          ([f"leg{i}:motor_speed" for i in legs], labels, "motor speed [rad/s]")],
                    "Leg drives: currents, tracking errors, speeds")


def _sketch_view(base, top):
    """(view, axis labels) of 3-D sketches: the plot's vertical axis along the base-to-platform
    direction (the model's up axis); ``view(points)`` gives the plot's x, y, z of global points."""
    up = int(np.argmax(np.abs(np.mean(top, axis=0) - np.mean(base, axis=0))))
    order = {0: (1, 2, 0), 1: (0, 2, 1), 2: (0, 1, 2)}[up]
    flip = -1.0 if up == 1 else 1.0  # (x, -z, y) keeps a right-handed frame for y up
    names = "xyz"
    labels = [names[order[0]], ("-" if up == 1 else "") + names[order[1]], names[order[2]]]

    def view(points):
        points = np.asarray(points)
        return points[..., order[0]], flip * points[..., order[1]], points[..., order[2]]

    return view, labels


def kinematics_poses(result, columns: int = 8):
    """Every real forward solution of a kinematics result (or the damped-Newton pose alone), one
    small 3-D sketch each: base (grey), platform (blue), legs 1-6; the same scale for all."""
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the "3d" projection)

    solutions = result.solutions
    poses = list(solutions.solutions) if solutions is not None and solutions.solutions else [result.forward]
    points = [result.joint_points(pose) for pose in poses]
    base = points[0][0]
    tops = np.stack([top for _, top in points])
    view, labels = _sketch_view(base, tops[0])
    columns = min(columns, len(poses))
    rows = -(-len(poses) // columns)
    single = len(poses) == 1
    figure = free_figure(WIDTH, 4.2 if single else min(0.95 * rows + 0.5, 8.6))
    everything = np.vstack([base, tops.reshape(-1, 3)])
    low, high = everything.min(axis=0), everything.max(axis=0)
    centre, half = (low + high) / 2, max(float(np.max(high - low)) / 2, 1e-9)
    for k, top in enumerate(tops, 1):
        axis = figure.add_subplot(rows, columns, k, projection="3d")
        axis.plot(*view(np.vstack([base, base[:1]])), color="#404040", linewidth=0.8 if not single else 1.2)
        axis.plot(*view(np.vstack([top, top[:1]])), color=COLOURS["full"], linewidth=1.0 if not single else 1.6)
        for i in range(6):
            axis.plot(*view(np.vstack([base[i], top[i]])), color=LEG_COLOURS[i], linewidth=0.8 if not single else 1.4)
        for value, limits in zip(view(centre[None]), ("x", "y", "z")):
            getattr(axis, f"set_{limits}lim")(float(value[0]) - half, float(value[0]) + half)
        axis.set_box_aspect((1, 1, 1))
        if single:
            axis.set_xlabel(f"{labels[0]} [m]", fontsize=7)
            axis.set_ylabel(f"{labels[1]} [m]", fontsize=7)
            axis.set_zlabel(f"{labels[2]} [m]", fontsize=7)
            axis.tick_params(labelsize=6)
        else:
            axis.set_axis_off()
            axis.set_title(f"#{k}", fontsize=7, pad=0)
    what = "The damped-Newton pose" if single else f"All {len(poses)} real forward solutions"
    figure.suptitle(f"{what}: base grey, platform blue, legs 1-6", fontsize=9)
    return figure


def stewart_sketch(run, count: int = 4):
    """The platform, its legs and the base at ``count`` instants spread over the run (3-D)."""
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the "3d" projection)

    signals = run.signals
    base = np.array([[signals[f"leg{i}:base_{a}"].values[0] for a in "xyz"] for i in range(1, 7)])
    tops = np.stack([np.column_stack([signals[f"leg{i}:top_{a}"].values for a in "xyz"]) for i in range(1, 7)], axis=1)
    view, labels = _sketch_view(base, tops[0])
    instants = np.unique(np.linspace(0, run.time.size - 1, count).round().astype(int))
    figure = free_figure(WIDTH, 6.4)
    everything = np.vstack([base, tops.reshape(-1, 3)])
    low, high = everything.min(axis=0), everything.max(axis=0)
    centre, half = (low + high) / 2, max(float(np.max(high - low)) / 2, 1e-9)
    for k, index in enumerate(instants, 1):
        axis = figure.add_subplot(2, (len(instants) + 1) // 2, k, projection="3d")
        ring = np.vstack([base, base[:1]])
        axis.plot(*view(ring), color="#404040", linewidth=1.2)
        top = tops[index]
        axis.plot(*view(np.vstack([top, top[:1]])), color=COLOURS["full"], linewidth=1.6)
        for i in range(6):
            axis.plot(*view(np.vstack([base[i], top[i]])), color=LEG_COLOURS[i], linewidth=1.4)
        for value, limits in zip(view(centre[None]), ("x", "y", "z")):
            getattr(axis, f"set_{limits}lim")(float(value[0]) - half, float(value[0]) + half)
        axis.set_box_aspect((1, 1, 1))
        axis.set_xlabel(f"{labels[0]} [m]", fontsize=7)
        axis.set_ylabel(f"{labels[1]} [m]", fontsize=7)
        axis.set_zlabel(f"{labels[2]} [m]", fontsize=7)
        axis.tick_params(labelsize=6)
        axis.set_title(f"t = {run.time[index]:.4g} s", fontsize=8)
    figure.suptitle("Stewart platform: base (grey), platform (blue) and legs 1-6", fontsize=9)
    return figure


def multibody_figures(run) -> dict:
    """The figures of one multibody run, by name (empty for other runs)."""
    if not is_multibody_run(run):
        return {}
    out = {}
    if is_stewart_run(run):
        out["pose"] = platform_pose(run)
        out["legs"] = stewart_legs(run)
        out["upper_reactions"] = joint_reactions(run, [f"upper{i}" for i in range(1, 7)],
                                                 "Reactions of the upper joints on the platform (global)")
        out["lower_reactions"] = joint_reactions(run, [f"lower{i}" for i in range(1, 7)],
                                                 "Reactions of the base joints on the lower legs (global)")
        if "leg1:motor_current" in run.signals:
            out["drives"] = leg_drives(run)
        out["sketch"] = stewart_sketch(run)
        return out
    bodies = [name[: -len(":dwx")] for name in run.signals if name.endswith(":dwx")]
    for body in bodies[:6]:
        out[f"pose_{body}"] = platform_pose(run, body)
    joints = [name[: -len(":Fx")] for name in run.signals if name.endswith(":Fx")]
    if joints:
        out["reactions"] = joint_reactions(run, joints[:8], "Joint reactions on the joints' second bodies (global)")
    return out
