"""What the reports say and draw: one format per quantity, units in the heads, plot ranges from
the content, labels that cannot overlap, and envelopes that draw what the full trace draws."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from mechsim.report import figures as fig
from mechsim.report import formats as f


# ------------------------------------------------------------------------------- formats
@pytest.mark.parametrize("value, text", [
    (80.60142967, "80.601"), (159.8, "159.80"), (10774.6, "10775"), (0.387445, "0.38744"), (99999.7, "100000"),
    (1.0e9, "1.0000e+09"), (3.2e-6, "3.2000e-06"), (0.0, "0"), (None, "–"), (math.nan, "–"), (-12.5, "-12.500"),
])
def test_frequencies_have_five_significant_digits_in_fixed_point(value, text):
    assert f.hz(value) == text


def test_each_quantity_has_one_format():
    assert f.seconds(0.058134) == "0.05813" and f.seconds(1.0) == "1.000"
    assert f.db(17.2713) == "17.27" and f.db(-1.76e-9) == "0.00"  # no "-0.00", no "-1.76e-09 dB"
    assert f.deg(48.2314) == "48.2"
    assert f.percent(0.0241) == "2.41" and f.percent(1.0856e-5, 4) == "0.001086"
    assert f.overshoot(1.06e-10) == "0.0" and f.overshoot(34.496) == "34.5"
    assert f.num(92.35) == "92.35" and f.num(3667.0) == "3667" and f.num(1e9) == "1e+09" and f.num(3) == "3"
    assert f.num(True) == "yes" and f.num("0.000796, 1") == "0.000796, 1"
    assert f.rad_s_to_hz(2 * math.pi * 25.0) == pytest.approx(25.0)
    assert f.plural(1, "degree of freedom", "degrees of freedom") == "1 degree of freedom"
    assert f.plural(5, "degree of freedom", "degrees of freedom") == "5 degrees of freedom"


# ------------------------------------------------------------------------------ envelope
def _draw(x_range, y_range, x, y, pixels: int) -> np.ndarray:
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context({"path.simplify": False}):
        figure = Figure(figsize=(pixels / 100, 2), dpi=100)
        axis = figure.add_axes((0, 0, 1, 1))
        axis.set_axis_off()
        axis.plot(x, y, color="black", linewidth=1, antialiased=False)
        axis.set_xlim(*x_range)
        axis.set_ylim(*y_range)
        canvas = FigureCanvasAgg(figure)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., 0] < 128


@pytest.mark.parametrize("kind", ["random walk", "noisy sine", "steps"])
def test_envelope_draws_the_trace_to_within_one_pixel(kind):
    from scipy.ndimage import binary_dilation

    rng = np.random.default_rng(7)
    n, pixels = 40_000, 400
    x = np.linspace(0.0, 10.0, n)
    y = {"random walk": np.cumsum(rng.normal(size=n)), "noisy sine": np.sin(2 * np.pi * x) + 0.05 * rng.normal(size=n),
         "steps": np.round(5 * np.sin(x))}[kind]
    ex, ey = fig.envelope(x, y, pixels)
    assert ex.size < n / 10
    full = _draw((x[0], x[-1]), (y.min(), y.max()), x, y, pixels)
    reduced = _draw((x[0], x[-1]), (y.min(), y.max()), ex, ey, pixels)
    near = np.ones((3, 3), dtype=bool)
    assert not np.any(reduced & ~binary_dilation(full, near)), "the envelope draws a pixel more than one away from the trace"
    assert not np.any(full & ~binary_dilation(reduced, near)), "the trace draws a pixel more than one away from the envelope"


def test_envelope_keeps_every_column_extreme_and_both_ends():
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 5, 20_000))
    y = rng.normal(size=x.size)
    columns = 300
    ex, ey = fig.envelope(x, y, columns)
    assert np.all(np.diff(ex) > 0) and (ex[0], ex[-1], ey[0], ey[-1]) == (x[0], x[-1], y[0], y[-1])
    column = np.minimum(((x - x[0]) * (columns / (x[-1] - x[0]))).astype(int), columns - 1)
    kept = np.minimum(((ex - x[0]) * (columns / (x[-1] - x[0]))).astype(int), columns - 1)
    for c in (0, 17, 150, columns - 1):
        assert ey[kept == c].max() == y[column == c].max() and ey[kept == c].min() == y[column == c].min()
    short = np.arange(50.0)
    assert fig.envelope(short, short, columns)[0] is short  # nothing to gain: unchanged
    with_nan = y.copy()
    with_nan[5] = np.nan
    assert fig.envelope(x, with_nan, columns)[1] is with_nan


# -------------------------------------------------------------------- the bundled reports
def svg_texts(svg: str) -> list[str]:
    return [re.sub(r"<[^>]+>", "", t).strip() for t in re.findall(r"<text\b[^>]*>(.*?)</text>", svg, re.S)]


def test_a_mode_is_written_the_same_in_table_summary_and_figure(bundled_report, bundled_result):
    figures, html = bundled_report("sicomat_5m4s_axis")
    modal = bundled_result("sicomat_5m4s_axis").results["modal"]
    for mode in [m for m in modal.modes if not m.rigid_body]:
        text = f.hz(mode.frequency_hz)
        assert f'<td class="num">{text}</td>' in html  # modal table
        assert f"{text} Hz" in html.split('<section id="summary">')[1].split("</section>")[0] or mode.number > 4  # summary: first three
        assert f"mode {mode.number}: {text} Hz" in svg_texts(figures["mode_shapes"][0])  # figure legend
    assert "10775" in html and "1.077e+04" not in html and "1.0775e+04" not in html
    assert "5 degrees of freedom" in html and "1 degrees" not in html


@pytest.mark.parametrize("stem", ["sicomat_5m4s_axis", "emps"])
def test_the_report_opens_with_the_summary_linking_every_analysis(stem, bundled_report, bundled_result):
    """The first section is the summary: the verdict of the acceptance checks, then one group per
    analysis the case ran, each linked to its section of the report."""
    _, html = bundled_report(stem)
    result = bundled_result(stem)
    body = html.split("<body", 1)[1]
    assert re.findall(r'<section id="([^"]+)"', body)[0] == "summary"
    summary = body.split('<section id="summary">')[1].split("</section>")[0]
    comparison = result.results.get("compare")
    if comparison is not None and comparison.checks:
        verdict = f"All {len(comparison.checks)} acceptance checks passed." if comparison.passed else "acceptance checks failed."
        assert verdict in summary
    links = re.findall(r'<tr class="group"><th colspan="2"><a href="#([^"]+)">', summary)
    ran = {"modal": "modal", "reduce": "reduction", "frequency": "frequency", "tune": "tuning", "simulate": "simulation",
           "compare": "comparison"}
    assert sorted(links) == sorted(anchor for name, anchor in ran.items() if name in result.results)
    for anchor in links:
        assert f'id="{anchor}"' in body.split("</section>", 1)[1], anchor  # the section it links to is in the report


def test_gain_units_and_frequencies_in_hz(bundled_report):
    _, html = bundled_report("sicomat_5m4s_axis")
    assert "<td>kv [1/s]</td>" in html and "<td>kp [A/(m/s)]</td>" in html and "<td>ti [s]</td>" in html
    heads = re.findall(r"<t[hd][^>]*>([^<]*\[[^\]]+\])</t[hd]>", html)
    assert heads and not [h for h in heads if "rad/s" in h], heads  # every frequency in a head is in Hz


def test_acceptance_checks_are_percent_like_the_metrics_table(bundled_report, bundled_result):
    _, html = bundled_report("emps")
    comparison = bundled_result("emps").results["compare"]
    relative = comparison.signals["position"].metrics["relative_error"]
    summary = html.split('<section id="summary">')[1].split("</section>")[0]
    assert f"{f.percent(relative, 4)} %" in summary and "≤ 0.0138 %" in summary  # the case file says 0.0138 %
    assert f"{f.percent(relative, 4)}</td>" in html.split('<section id="comparison">')[1]


def test_loop_plots_span_the_loops_features_and_a_few_settling_times(bundled_result):
    frequency = bundled_result("sicomat_5m4s_axis").results["frequency"]
    loops = {f"{name} loop": a for name, a in frequency.loops.items()}
    steps = fig.loop_steps(loops)
    for axis, analysis in zip(steps.axes, frequency.loops.values()):
        settling = analysis.step.settling_time_s
        assert settling < axis.get_xlim()[1] <= fig.SETTLING_SPAN * settling * (1 + 1e-9)
        assert axis.get_xlim()[1] < analysis.step_time[-1] / 2  # the closed-loop step ran far longer
    speed = frequency.loops["speed"]
    bode = fig.loop_bode(loops, "speed", first_mode_hz=80.6)
    mag = bode.axes[0]
    low, high = mag.get_xlim()
    features = [v / (2 * math.pi) for v in (speed.margins.crossover_rad_s, speed.margins.phase_crossover_rad_s, speed.bandwidth_rad_s)]
    assert low == pytest.approx(min(features + [80.6]) / 10) and high <= speed.omega[-1] / (2 * math.pi) * (1 + 1e-9)
    assert low > 10 * speed.omega[0] / (2 * math.pi)  # not from the grid's 1e-4 Hz
    assert not mag.texts and not bode.axes[1].texts  # margins are legend entries, never text on the data


def test_overlaid_margins_are_legend_entries_not_labels_on_the_plot(bundled_result):
    tuning = bundled_result("sicomat_5m4s_axis").results["tune"]
    loops = {f"{label} {name}": a for label, part in (("initial", tuning.initial), ("tuned", tuning.optimised))
             for name, a in part.loops.items()}
    bode = fig.loop_bode(loops, "speed")
    entries = [t.get_text() for t in bode.legends[0].get_texts()]
    assert len(entries) == 2 and all("PM" in e and "GM" in e for e in entries)
    assert entries[0].startswith("initial speed") and entries[1].startswith("tuned speed")
    assert not any(axis.texts for axis in bode.axes)


def test_reduction_bode_floor_is_relative_to_the_peak(bundled_result):
    reductions = bundled_result("sicomat_5m4s").results["reduce"].results
    chosen, _ = fig.pairs(reductions[0].full)
    figure = fig.bode_comparison(list(reductions), chosen)
    magnitudes = [a for a in figure.axes if a.get_ylabel() == "magnitude [dB]"]
    assert len(magnitudes) == len(chosen)
    # a decade below the first full-model mode or the frequency of a largest error, if lower
    lowest = min([reductions[0].natural_frequencies_hz("full")[0]] + [r.hinf_error_frequency_hz for r in reductions])
    for axis in magnitudes:
        low, high = axis.get_ylim()
        peak = max(float(np.max(line.get_ydata())) for line in axis.get_lines())
        assert low >= peak - fig.DB_FLOOR - 0.2 * fig.DB_FLOOR and high > peak  # not down to -400 dB
        assert axis.get_xlim()[0] == pytest.approx(lowest / 10)


def test_trade_offs_are_the_undominated_reductions(bundled_result):
    reductions = bundled_result("cdplayer").results["reduce"]
    front = reductions.trade_offs()
    assert front

    def dominated(r, by):
        return by.order <= r.order and by.hinf_error_relative <= r.hinf_error_relative and (
            by.order < r.order or by.hinf_error_relative < r.hinf_error_relative)

    for r in reductions.results:
        beaten = any(dominated(r, o) for o in reductions.results)
        assert (r in front) != beaten
    assert [r.order for r in front] == sorted(r.order for r in front)


def test_modal_truncation_lists_kept_modes_numbered_in_ascending_frequency(bundled_result):
    modal = next(r for r in bundled_result("cdplayer").results["reduce"].results if r.method == "modal")
    assert [m["mode"] for m in modal.kept_modes] == list(range(1, len(modal.kept_modes) + 1))
    frequencies = [m["frequency_hz"] for m in modal.kept_modes]
    assert frequencies == sorted(frequencies) and len(frequencies) * 2 >= modal.order - 1


@pytest.mark.parametrize("labels", [
    ["short", "also short", "a third"],
    [f"position_reference of run number {i} (a long descriptive run name)" for i in range(4)],
    ["one label far longer than the figure is wide: " + "word " * 40],
])
def test_legends_stay_inside_the_figure(labels):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    layout = fig.Layout([1.5], legend=labels)
    lines = [layout.axes[0].plot([0, 1], [0, k], label=label)[0] for k, label in enumerate(labels)]
    layout.legend(lines, labels)
    canvas = FigureCanvasAgg(layout.figure)
    canvas.draw()
    box = layout.figure.legends[0].get_window_extent(canvas.get_renderer())
    axes = layout.axes[0].get_window_extent(canvas.get_renderer())
    width, height = canvas.get_width_height()
    assert 0 <= box.x0 and box.x1 <= width and box.y1 <= height  # nothing cut at the figure's edge
    assert box.y0 >= axes.y1  # the band is above the axes, not on the data
