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
        "svg.fonttype": "none",  # text stays text: 5x faster to write and smaller files
        "font.size": 9,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "figure.dpi": 100,
    })
    return plt


def to_svg(figure) -> str:
    """Serialise a figure to an SVG string without a creation date (reproducible reports)."""
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", metadata={"Date": None, "Creator": "mechsim"})  # figures lay themselves out (constrained layout)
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
    figure, axis = plt.subplots(figsize=(7.0, 3.4), layout="constrained")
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
    return figure


RUN_STYLES = ["-", "--", ":", "-."]

#: Longest line drawn as is; longer ones are thinned to the min and max of each of
#: MAX_POINTS/2 buckets, which looks the same at print resolution (a 7-inch axis is ~2000 dots
#: at 300 dpi) and keeps every peak, but makes the SVG and the PDF ten times smaller.
MAX_POINTS = 1500


def envelope(x: np.ndarray, y: np.ndarray, max_points: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) thinned to the minimum and maximum of each bucket of samples, in time order."""
    max_points = max_points or MAX_POINTS
    n = y.size
    if n <= max_points:
        return x, y
    size = -(-n // (max_points // 2))  # samples per bucket, rounded up
    buckets = -(-n // size)
    padded = np.full(buckets * size, np.nan)
    padded[:n] = y
    blocks = padded.reshape(buckets, size)
    offsets = np.arange(buckets) * size
    with np.errstate(invalid="ignore"):
        low_at = offsets + np.nanargmin(blocks, axis=1)
        high_at = offsets + np.nanargmax(blocks, axis=1)
    index = np.column_stack((np.minimum(low_at, high_at), np.maximum(low_at, high_at))).ravel()
    return x[index], y[index]


def _panel(axis, runs, names, ylabel):
    plotted = False
    for style, run in zip(RUN_STYLES * 4, runs):
        for colour, name in zip(MODE_COLOURS * 2, names):
            if name in run.signals:
                label = name if len(runs) == 1 else f"{name} ({run.name})"
                axis.plot(*envelope(run.time, run.signals[name].values), style, color=colour, linewidth=1.1, label=label)
                plotted = True
    axis.set_ylabel(ylabel)
    if plotted:
        axis.legend(fontsize=7, loc="best")
    return plotted


def time_histories(runs, panels):
    """Stacked time histories sharing the time axis; ``panels`` = [(signal names, y label), ...]."""
    plt = _pyplot()
    panels = [(names, label) for names, label in panels if any(n in r.signals for r in runs for n in names)]
    figure, axes = plt.subplots(len(panels), 1, figsize=(7.0, 1.9 * len(panels) + 0.6), sharex=True, squeeze=False, layout="constrained")
    for axis, (names, label) in zip(axes[:, 0], panels):
        _panel(axis, runs, names, label)
    axes[-1, 0].set_xlabel("time [s]")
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
    if not panels:  # a model kind without bodies or a controller: its signals, grouped by unit
        for name, signal in run.signals.items():
            by_unit.setdefault(signal.unit, []).append(name)
        panels = [(names[:8], f"[{signal_unit}]" if signal_unit else "") for signal_unit, names in list(by_unit.items())[:6]]
    return panels


def torque_speed_curves(curves):
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(6.5, 3.6), layout="constrained")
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
    return figure


def _pair_label(full, i: int, j: int) -> str:
    out_unit = full.output_units[i] if full.output_units else ""
    in_unit = full.input_units[j] if full.input_units else ""
    unit = f" [{out_unit}/{in_unit}]" if out_unit or in_unit else ""
    return f"{full.output_names[i]} / {full.input_names[j]}{unit}"


def _pairs(full, limit: int = 4):
    pairs = [(i, j) for i in range(len(full.output_names)) for j in range(len(full.input_names))]
    return pairs[:limit], len(pairs)


def hankel_values(result):
    plt = _pyplot()
    hsv = result.hankel_singular_values
    figure, axis = plt.subplots(figsize=(6.5, 3.0), layout="constrained")
    index = np.arange(1, len(hsv) + 1)
    floor = max(hsv.max() * 1e-17, 1e-300)
    values = np.maximum(hsv, floor)
    kept = index <= result.cut
    axis.bar(index[kept], values[kept], color=COLOURS["full"], label="kept")
    axis.bar(index[~kept], values[~kept], color=COLOURS["reduced"], label="truncated")
    axis.axvline(result.cut + 0.5, color=COLOURS["limit"], linestyle="--", linewidth=1, label=f"cut after {result.cut}")
    axis.set_yscale("log")
    axis.set_xlabel("index (stable part)")
    axis.set_ylabel("Hankel singular value [-]")
    axis.set_title(f"Hankel singular values: bound 2*sum(tail) = {result.error_bound:.3g}, "
                   f"measured H-inf error {result.hinf_error:.3g}", fontsize=8)
    axis.legend(fontsize=7)
    return figure


def bode_comparison(result):
    plt = _pyplot()
    data = result.responses
    pairs, total = _pairs(result.full)
    figure, axes = plt.subplots(2 * len(pairs), 1, figsize=(7.0, 2.2 * 2 * len(pairs)), sharex=True, squeeze=False, layout="constrained")
    hz = data["omega"] / (2 * np.pi)
    for k, (i, j) in enumerate(pairs):
        mag, phase = axes[2 * k, 0], axes[2 * k + 1, 0]
        for key, colour, style in (("full", COLOURS["full"], "-"), ("reduced", COLOURS["reduced"], "--")):
            g = data[key][:, i, j]
            mag.semilogx(hz, 20 * np.log10(np.maximum(np.abs(g), 1e-300)), style, color=colour, label=f"{key} (order {result.full_order if key == 'full' else result.order})")
            phase.semilogx(hz, np.degrees(np.unwrap(np.angle(g))), style, color=colour)
        mag.set_ylabel("magnitude [dB]")
        phase.set_ylabel("phase [deg]")
        mag.set_title(_pair_label(result.full, i, j), fontsize=8)
        mag.legend(fontsize=7)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    from matplotlib.ticker import LogLocator, NullLocator

    for axis in axes[:, 0]:
        # minor ticks over ten decades on eight shared axes made this figure take seconds to draw
        axis.xaxis.set_major_locator(LogLocator(numticks=12))
        axis.xaxis.set_minor_locator(NullLocator())
    if total > len(pairs):
        figure.suptitle(f"first {len(pairs)} of {total} input-output pairs", fontsize=8)
    return figure


def step_comparison(result):
    plt = _pyplot()
    data = result.responses
    pairs, total = _pairs(result.full)
    figure, axes = plt.subplots(len(pairs), 1, figsize=(7.0, 2.0 * len(pairs) + 0.4), sharex=True, squeeze=False, layout="constrained")
    for axis, (i, j) in zip(axes[:, 0], pairs):
        axis.plot(data["time"], data["step_full"][:, i, j], "-", color=COLOURS["full"], label=f"full (order {result.full_order})")
        axis.plot(data["time"], data["step_reduced"][:, i, j], "--", color=COLOURS["reduced"], label=f"reduced (order {result.order})")
        axis.set_ylabel("step response")
        axis.set_title(_pair_label(result.full, i, j) + " (unit step)", fontsize=8)
        axis.legend(fontsize=7)
    axes[-1, 0].set_xlabel("time [s]")
    return figure


def loop_bode(loops: dict, title: str = ""):
    """Open-loop Bode diagrams of the cascade loops with crossover and phase-crossover marked.

    ``loops``: label -> LoopAnalysis (several labels overlay, e.g. initial and tuned)."""
    plt = _pyplot()
    names = sorted({a.name for a in loops.values()}, key=lambda n: 0 if n == "speed" else 1)
    figure, axes = plt.subplots(2 * len(names), 1, figsize=(7.0, 2.3 * 2 * len(names)), squeeze=False, layout="constrained")
    for row, name in enumerate(names):
        mag, phase = axes[2 * row, 0], axes[2 * row + 1, 0]
        for (label, analysis), colour, style in zip(loops.items(), MODE_COLOURS, RUN_STYLES):
            if analysis.name != name:
                continue
            hz = analysis.omega / (2 * np.pi)
            values = analysis.open_loop
            mag.semilogx(hz, 20 * np.log10(np.abs(values)), style, color=colour, label=label)
            phase.semilogx(hz, np.degrees(np.unwrap(np.angle(values))), style, color=colour)
            m = analysis.margins
            if m.crossover_rad_s:
                for axis in (mag, phase):
                    axis.axvline(m.crossover_rad_s / (2 * np.pi), color=colour, linewidth=0.7, linestyle=":")
                mag.annotate(f"PM {m.phase_margin_deg:.1f} deg", (m.crossover_rad_s / (2 * np.pi), 0), fontsize=7, color=colour,
                             xytext=(4, 4), textcoords="offset points")
            if m.phase_crossover_rad_s and m.gain_margin_db is not None:
                mag.annotate(f"GM {m.gain_margin_db:.1f} dB", (m.phase_crossover_rad_s / (2 * np.pi), -m.gain_margin_db), fontsize=7,
                             color=colour, xytext=(4, -10), textcoords="offset points")
                mag.plot([m.phase_crossover_rad_s / (2 * np.pi)] * 2, [0, -m.gain_margin_db], color=colour, linewidth=1.2)
        mag.axhline(0, color="black", linewidth=0.6)
        phase.axhline(-180, color="black", linewidth=0.6)
        mag.set_ylabel("open-loop gain [dB]")
        phase.set_ylabel("phase [deg]")
        mag.set_title(f"{name} loop (broken at the {'speed controller output' if name == 'speed' else 'speed set-point'})", fontsize=8)
        mag.legend(fontsize=7)
        phase.set_xlabel("frequency [Hz]")
    if title:
        figure.suptitle(title, fontsize=9)
    return figure


def nichols(loops: dict):
    """Nichols charts (open-loop gain vs phase) with closed-loop M contours, as SICOMAT shows them."""
    plt = _pyplot()
    names = sorted({a.name for a in loops.values()}, key=lambda n: 0 if n == "speed" else 1)
    figure, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names), 3.6), squeeze=False, layout="constrained")
    phase_grid = np.linspace(-360, 0, 361)
    gain_grid = np.linspace(-40, 40, 321)
    pp, gg = np.meshgrid(np.radians(phase_grid), gain_grid)
    loop_gain = 10 ** (gg / 20) * np.exp(1j * pp)
    closed = 20 * np.log10(np.abs(loop_gain / (1 + loop_gain)))
    levels = [-12, -6, -3, -1, 0.5, 1, 2.3, 3, 6, 12]
    for axis, name in zip(axes[0], names):
        contours = axis.contour(phase_grid, gain_grid, closed, levels=levels, colors="#9e9e9e", linewidths=0.5)
        axis.clabel(contours, fmt="%g dB", fontsize=6)
        for (label, analysis), colour, style in zip(loops.items(), MODE_COLOURS, RUN_STYLES):
            if analysis.name != name:
                continue
            values = analysis.open_loop
            phase = np.degrees(np.unwrap(np.angle(values)))
            phase = phase - 360 * np.round((phase[len(phase) // 2] + 180) / 360)  # centre on the -180 deg axis
            axis.plot(phase, 20 * np.log10(np.abs(values)), style, color=colour, linewidth=1.1, label=label)
        axis.plot([-180], [0], "x", color=COLOURS["limit"])
        axis.set_xlim(-360, 0)
        axis.set_ylim(-40, 40)
        axis.set_xlabel("open-loop phase [deg]")
        axis.set_ylabel("open-loop gain [dB]")
        axis.set_title(f"{name} loop, Nichols chart", fontsize=8)
        axis.legend(fontsize=6, loc="lower left")
    return figure


def loop_steps(loops: dict):
    plt = _pyplot()
    names = sorted({a.name for a in loops.values()}, key=lambda n: 0 if n == "speed" else 1)
    figure, axes = plt.subplots(len(names), 1, figsize=(7.0, 2.4 * len(names)), squeeze=False, layout="constrained")
    for axis, name in zip(axes[:, 0], names):
        for (label, analysis), colour, style in zip(loops.items(), MODE_COLOURS, RUN_STYLES):
            if analysis.name != name:
                continue
            info = analysis.step
            text = "unstable" if info.get("unstable") else (f"overshoot {info['overshoot_percent']:.1f} %, rise {info['rise_time_s'] * 1e3:.3g} ms"
                                                           if info.get("rise_time_s") else "")
            axis.plot(analysis.step_time, analysis.step_response, style, color=colour, label=f"{label}: {text}")
        axis.axhline(1.0, color="black", linewidth=0.5)
        axis.set_ylabel(f"{name} [per unit step]")
        axis.set_title(f"closed {name} loop, unit step of its set-point", fontsize=8)
        axis.legend(fontsize=7)
    axes[-1, 0].set_xlabel("time [s]")
    return figure


def comparison_signal(comparison, signal, detail: float = 0.5):
    """Measured and simulated signal overlaid (top), their residual (middle) and a detail of
    ``detail`` seconds around the largest error (bottom), where the full record hides it."""
    plt = _pyplot()
    figure, (top, middle, bottom) = plt.subplots(3, 1, figsize=(7.0, 5.4), height_ratios=(2.0, 1.0, 1.6), layout="constrained")
    measured_style = {"color": COLOURS["measured"], "linewidth": 1.2, "label": "measured"}
    simulated_style = {"color": COLOURS["simulated"], "linewidth": 1.0, "linestyle": "--", "label": f"simulated ({comparison.run})"}
    top.plot(*envelope(signal.time, signal.measured), **measured_style)
    top.plot(*envelope(signal.time, signal.simulated), **simulated_style)
    top.set_ylabel(f"{signal.name} [{signal.unit}]")
    top.legend(fontsize=7, loc="best")
    relative = signal.metrics["relative_error"]
    top.set_title(f"{signal.name}: measured vs simulated (relative error {100 * relative:.4g} %)")
    middle.plot(*envelope(signal.time, signal.residual), color=COLOURS["limit"], linewidth=0.8)
    middle.axhline(0.0, color="black", linewidth=0.6)
    middle.set_ylabel(f"residual [{signal.unit}]")
    middle.set_xlabel("time [s]")
    middle.sharex(top)
    worst = float(signal.time[int(np.argmax(np.abs(signal.residual)))])
    start = max(float(signal.time[0]), worst - detail / 2)
    stop = min(float(signal.time[-1]), start + detail)
    inside = (signal.time >= start) & (signal.time <= stop)
    bottom.plot(signal.time[inside], signal.measured[inside], marker=".", markersize=2, **measured_style)
    bottom.plot(signal.time[inside], signal.simulated[inside], **simulated_style)
    bottom.set_ylabel(f"{signal.name} [{signal.unit}]")
    bottom.set_xlabel("time [s]")
    bottom.set_title(f"detail around the largest error (t = {worst:.4g} s)", fontsize=8)
    top.axvspan(start, stop, color=COLOURS["reference"], alpha=0.15, linewidth=0)
    return figure


def tube_plot(signal):
    """The tolerance tube around the measured signal, drawn relative to the measurement (the tube
    is often far narrower than the signal's range): edges minus measured, simulated minus measured,
    samples outside the tube marked."""
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(7.0, 2.9), layout="constrained")
    lower = signal.tube_lower - signal.measured
    upper = signal.tube_upper - signal.measured
    t_low, lower = envelope(signal.time, lower)
    t_up, upper = envelope(signal.time, upper)
    axis.fill_between(t_low, lower, np.interp(t_low, t_up, upper), color=COLOURS["reference"], alpha=0.25, linewidth=0, label="tube")
    axis.plot(*envelope(signal.time, -signal.residual), color=COLOURS["simulated"], linewidth=0.9, label="simulated − measured")
    outside = (signal.simulated < signal.tube_lower) | (signal.simulated > signal.tube_upper)
    if np.any(outside):
        axis.plot(signal.time[outside], -signal.residual[outside], "x", color=COLOURS["limit"], markersize=3,
                  label=f"outside ({100 * np.mean(outside):.3g} %)")
    axis.set_xlabel("time [s]")
    axis.set_ylabel(f"{signal.name} − measured [{signal.unit}]")
    axis.set_title(f"{signal.name}: tolerance tube")
    axis.legend(fontsize=7, loc="best")
    return figure


# --------------------------------------------------------------------------- 3-D multibody (issue 13)
# Self-contained: these figures read only the signals of a multibody run (SimulationResult) --
# the Stewart platform's joint points leg<i>:base_x|y|z and leg<i>:top_x|y|z, leg<i>:length|force,
# the joints' reactions <joint>:Fx|Fy|Fz, the drives' leg<i>:motor_current and leg<i>:position_error.

LEG_COLOURS = MODE_COLOURS[:6]


def is_stewart_run(run) -> bool:
    return all(f"leg{i}:top_x" in run.signals for i in range(1, 7))


def is_multibody_run(run) -> bool:
    return is_stewart_run(run) or any(name.endswith(":dwx") for name in run.signals)  # a body's angular acceleration


def _stacked(run, panels, title: str):
    """Stacked panels sharing the time axis: ``panels`` = [(names, labels, y label), ...]."""
    plt = _pyplot()
    panels = [(names, labels, ylabel) for names, labels, ylabel in panels if any(n in run.signals for n in names)]
    figure, axes = plt.subplots(len(panels), 1, figsize=(7.0, 1.8 * len(panels) + 0.6), sharex=True, squeeze=False,
                                layout="constrained")
    for axis, (names, labels, ylabel) in zip(axes[:, 0], panels):
        for colour, name, label in zip(MODE_COLOURS * 2, names, labels):
            if name in run.signals:
                axis.plot(*envelope(run.time, run.signals[name].values), color=colour, linewidth=1.0, label=label)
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
                          ([f"leg{i}:position_error" for i in legs], labels, "tracking error [m]"),
                          ([f"leg{i}:motor_speed" for i in legs], labels, "motor speed [rad/s]")],
                    "Leg drives: currents, tracking errors, speeds")


def stewart_sketch(run, count: int = 4):
    """The platform, its legs and the base at ``count`` instants spread over the run (3-D)."""
    plt = _pyplot()
    signals = run.signals
    base = np.array([[signals[f"leg{i}:base_{a}"].values[0] for a in "xyz"] for i in range(1, 7)])
    tops = np.stack([np.column_stack([signals[f"leg{i}:top_{a}"].values for a in "xyz"]) for i in range(1, 7)], axis=1)
    # draw with the plot's vertical axis along the base-to-platform direction (the model's up axis)
    up = int(np.argmax(np.abs(tops[0].mean(axis=0) - base.mean(axis=0))))
    order = {0: (1, 2, 0), 1: (0, 2, 1), 2: (0, 1, 2)}[up]
    flip = -1.0 if up == 1 else 1.0  # (x, -z, y) keeps a right-handed frame for y up
    names = "xyz"
    labels = [names[order[0]], ("-" if up == 1 else "") + names[order[1]], names[order[2]]]

    def view(points):
        points = np.asarray(points)
        return points[..., order[0]], flip * points[..., order[1]], points[..., order[2]]

    instants = np.unique(np.linspace(0, run.time.size - 1, count).round().astype(int))
    figure = plt.figure(figsize=(7.0, 6.4), layout="constrained")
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
