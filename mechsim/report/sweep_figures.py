"""Figures of the sweep section of the report (``mechsim sweep``): each output over one parameter
(a line), over two (a heat map on the grid), or its distribution over Monte Carlo points (a
histogram with the 5 %, 50 % and 95 % quantiles), or its sensitivity indices (bars with their
bootstrap intervals: Morris mu* and sigma, Sobol S1 and ST; none when a point failed). Points that did not succeed have no value and
are left blank (heat map) or out (line, histogram); the failed-points table of the section lists
them. Every number drawn is a cell of the sweep table or an index of ``SweepResult.sensitivity``.
"""

from __future__ import annotations

import numpy as np

from .figures import COLOURS, WIDTH, free_figure

#: a parameter axis is drawn in log when its values are of one sign and span more than this ratio
LOG_RATIO = 10.0


def _label(path: str, unit: str) -> str:
    return f"{path} [{unit}]" if unit not in ("SI", "1", "") else path


def _log(values: np.ndarray) -> bool:
    values = values[np.isfinite(values)]
    return bool(values.size and (np.all(values > 0) or np.all(values < 0))
                and np.max(np.abs(values)) / np.min(np.abs(values)) > LOG_RATIO)


def _ok_values(table, name: str) -> np.ndarray:
    """The output's values, NaN where the point did not succeed."""
    values = table[name].to_numpy(dtype=float).copy()
    values[(table["status"] != "ok").to_numpy()] = np.nan
    return values


def sweep_figures(result) -> dict:
    """Output name -> its figure (an empty dict for a grid of more than two parameters: the table
    is the result then)."""
    plan, table = result.plan, result.table
    out = {}
    if plan.kind == "sensitivity":
        for name, found in result.sensitivity.items():
            if found["indices"] is not None:
                out[name] = sensitivity_bars(found["indices"], plan.sensitivity.method, name, plan.outputs[name])
    elif plan.kind == "monte_carlo":
        for name in plan.outputs:
            out[name] = histogram(table, name, plan.outputs[name])
    elif len(plan.parameters) == 1:
        for name in plan.outputs:
            out[name] = line(table, name, plan.parameters[0], plan.units[0], plan.outputs[name])
    elif len(plan.parameters) == 2:
        for name in plan.outputs:
            out[name] = heat_map(table, name, plan.parameters, plan.units, plan.outputs[name])
    return out


def line(table, name: str, parameter: str, unit: str, path: str):
    figure = free_figure(WIDTH, 3.0)
    axes = figure.subplots()
    x = table[parameter].to_numpy(dtype=float)
    y = _ok_values(table, name)
    order = np.argsort(x)
    axes.plot(x[order], y[order], color=COLOURS["full"], marker="o", markersize=3, linewidth=1.0)
    if _log(x):
        axes.set_xscale("log")
    axes.set_xlabel(_label(parameter, unit))
    axes.set_ylabel(name)
    axes.set_title(f"{name} = {path}")
    return figure


def heat_map(table, name: str, parameters: tuple[str, str], units: tuple[str, str], path: str):
    """The output on the grid of two parameters (cells centred on the grid values; blank: no value)."""
    figure = free_figure(WIDTH, 4.2)
    axes = figure.subplots()
    xs = np.unique(table[parameters[0]].to_numpy(dtype=float))
    ys = np.unique(table[parameters[1]].to_numpy(dtype=float))
    grid = np.full((ys.size, xs.size), np.nan)
    values = _ok_values(table, name)
    ix = np.searchsorted(xs, table[parameters[0]].to_numpy(dtype=float))
    iy = np.searchsorted(ys, table[parameters[1]].to_numpy(dtype=float))
    grid[iy, ix] = values
    mesh = axes.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(grid), cmap="viridis", shading="flat")
    figure.colorbar(mesh, ax=axes, label=name)
    if _log(xs):
        axes.set_xscale("log")
    if _log(ys):
        axes.set_yscale("log")
    axes.set_xlabel(_label(parameters[0], units[0]))
    axes.set_ylabel(_label(parameters[1], units[1]))
    axes.set_title(f"{name} = {path}")
    axes.grid(False)
    return figure


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell edges around grid values: midpoints (geometric on a log axis), the ends mirrored."""
    if values.size == 1:
        return np.array([values[0] * 0.9, values[0] * 1.1]) if values[0] else np.array([-0.5, 0.5])
    if _log(values):
        logs = np.log(np.abs(values))
        mid = (logs[1:] + logs[:-1]) / 2
        edges = np.concatenate([[2 * logs[0] - mid[0]], mid, [2 * logs[-1] - mid[-1]]])
        return np.sign(values[0]) * np.exp(edges)
    mid = (values[1:] + values[:-1]) / 2
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def histogram(table, name: str, path: str):
    figure = free_figure(WIDTH, 3.0)
    axes = figure.subplots()
    values = _ok_values(table, name)
    values = values[np.isfinite(values)]
    if values.size:
        bins = int(np.clip(np.sqrt(values.size), 5, 50))
        axes.hist(values, bins=bins, color=COLOURS["full"], alpha=0.8)
        for q, style in ((0.05, ":"), (0.5, "-"), (0.95, ":")):
            value = float(np.quantile(values, q))
            axes.axvline(value, color=COLOURS["limit"], linestyle=style, linewidth=1.0,
                         label=f"{100 * q:.0f} %: {value:.5g}")
        axes.legend(fontsize=7, loc="upper right")
    axes.set_xlabel(name)
    axes.set_ylabel("points")
    axes.set_title(f"{name} = {path} ({values.size} points with a value)")
    return figure


def sensitivity_bars(indices: dict, method: str, name: str, path: str):
    """One group of bars per case path: Morris mu* (with its bootstrap interval) and sigma, in the
    output's unit per range of the path; Sobol S1 and ST (with their intervals), fractions of the
    output's variance."""
    paths = list(indices)
    height = min(1.5 + 0.45 * len(paths), 8.0)
    figure = free_figure(WIDTH, height)
    axes = figure.subplots()
    y = np.arange(len(paths))
    if method == "morris":
        pairs = (("mu_star", "mu_star_conf", "mu* (mean |elementary effect|)"), ("sigma", None, "sigma (spread)"))
        unit = f"{name} per range of the path"
    else:
        pairs = (("S1", "S1_conf", "S1 (first order)"), ("ST", "ST_conf", "ST (total)"))
        unit = "fraction of the variance"
    width = 0.38
    for i, (key, conf, label) in enumerate(pairs):
        values = [indices[p][key] for p in paths]
        errors = [indices[p][conf] for p in paths] if conf else None
        axes.barh(y + (i - 0.5) * width, values, height=width, xerr=errors, capsize=2,
                  color=(COLOURS["full"], COLOURS["reduced"])[i], label=label)
    axes.set_yticks(y, [_short(p) for p in paths], fontsize=7)
    axes.invert_yaxis()
    axes.axvline(0.0, color="#808080", linewidth=0.6)
    axes.set_xlabel(unit)
    figure.legend(fontsize=7, loc="outside lower center", ncols=2)
    axes.set_title(f"{name} = {path}: {method} indices, 95 % bootstrap intervals")
    return figure


def _short(path: str, limit: int = 34) -> str:
    """A case path short enough for a tick label (its end, where the names differ)."""
    return path if len(path) <= limit else "..." + path[-(limit - 3):]
