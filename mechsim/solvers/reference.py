"""The reference solver: SciPy's variable-step integrators on any System, restarted at every mode event.

Plain and slow on purpose: it asks the system only for the protocol's ``rhs``, ``guard_excess``,
``settle`` and ``initial_modes``, locates events with ``solve_ivp``'s event functions, and runs the
controller through the same law as every other solver (:mod:`mechsim.control.cascade`). Tests pin
the fast paths against it.

* A sampled controller: the controller ticks at each sample instant; between them the plant is
  integrated with the command held (zero-order hold).
* A continuous controller: the integrators of the cascade are states beside the plant's, their
  rates from :func:`~mechsim.control.cascade.cascade_law`.
* No controller: the reference (plus any command offset) is the command.
"""

from __future__ import annotations

import math
import time
import numpy as np

from ..errors import AnalysisError
from .records import Records

# a held element whose stick/slip decision chatters (its holding force hovers at the limit, so a
# slip ends at once) is kept held until the end of the integration piece after ZENO_EVENTS events
# in a row without time advancing, as the sampled solver does; STALL_LIMIT such events: an error
ZENO_EVENTS = 8
STALL_LIMIT = 100


class _Events:
    """solve_ivp event functions of a system's elements in fixed modes, sharing one evaluation of
    ``guard_excess`` per (t, z)."""

    def __init__(self, system, n: int, inputs, modes, locked=()):
        self.system, self.n, self.inputs, self.modes = system, n, inputs, modes
        self._at = None
        self._value = None
        self.indices = [j for j in range(len(modes)) if system.elements[j].piecewise_linear and j not in locked]
        self.functions = [self._make(j) for j in self.indices]

    def _excess(self, t, z):
        key = (t, z.tobytes())
        if key != self._at:
            self._at, self._value = key, self.system.guard_excess(z[: self.n], self.inputs(t, z), self.modes)
        return self._value

    def _make(self, j):
        def event(t, z):
            return -float(self._excess(t, z)[j])

        event.terminal = True
        event.direction = -1
        return event


IMPLICIT = ("Radau", "BDF", "LSODA")


def integrate(system, t0: float, t1: float, z: np.ndarray, modes: np.ndarray, derivative, inputs, *, n: int,
              rtol: float, atol: float, method: str, t_eval=None, max_step: float = math.inf, name: str = "run",
              jacobian=None):
    """Integrate ``z' = derivative(t, z, modes)`` from t0 to t1 with mode events; returns
    (z at t1, modes at t1, [(times, states, modes)] on ``t_eval``, events, evaluations).
    ``jacobian(modes)``: d(z')/dz in a mode (constant within it), for the implicit methods."""
    from scipy.integrate import solve_ivp

    pieces = []
    events = evaluations = stalls = 0
    locked: set[int] = set()
    t = t0
    first = True
    while t < t1:
        handler = _Events(system, n, inputs, modes, locked)
        grid = None
        if t_eval is not None:
            grid = t_eval[(t_eval >= t) if first else (t_eval > t)]
            grid = grid[grid <= t1]
        current = modes.copy()
        options = {}
        if jacobian is not None and method in IMPLICIT:
            jac = jacobian(current)
            if jac is not None:
                options["jac"] = jac
        sol = solve_ivp(lambda tt, zz: derivative(tt, zz, current), (t, t1), z, method=method,
                        t_eval=grid if grid is not None and grid.size else None, events=handler.functions or None,
                        rtol=rtol, atol=atol, max_step=max_step, **options)
        if not sol.success:
            raise AnalysisError(f"{name}: {method} failed at t = {sol.t[-1] if np.size(sol.t) else t:.6g} s: {sol.message}")
        evaluations += int(sol.nfev)
        if grid is not None and grid.size and np.size(sol.t):
            times = np.asarray(sol.t)
            pieces.append((times, np.asarray(sol.y).T, np.repeat(current[None, :], times.size, axis=0)))
        first = False
        if sol.status != 1:  # reached t1: the last column is the state there (t_eval, when given, ends at t1)
            z = np.asarray(sol.y, dtype=float)[:, -1]
            break
        hits = [(ev[0], k) for k, ev in enumerate(sol.t_events) if np.size(ev)]
        t_event = min(time_ for time_, _ in hits)
        crossed = np.zeros(len(modes), dtype=bool)
        z_event = None
        for time_, k in hits:
            if time_ == t_event:
                crossed[handler.indices[k]] = True
                z_event = np.array(sol.y_events[k][0], dtype=float)
        # an event within 1e-12 (relative) of the previous one: time did not advance
        stalls = stalls + 1 if t_event - t < 1e-12 * max(t1, 1.0) else 0
        if stalls > STALL_LIMIT:
            raise AnalysisError(f"{name}: mode events repeat without time advancing at t = {t:.6g} s (chattering)")
        if stalls and stalls % ZENO_EVENTS == 0:
            locked |= {j for j in np.nonzero(crossed)[0] if any(system.elements[j].held(int(m)) for m in system.elements[j].Mode)}
        modes, x = system.settle(z_event[:n], inputs(t_event, z_event), modes, crossed, keep_held=locked)
        z_event[:n] = x
        z, t = z_event, t_event
        events += 1
    return z, modes, pieces, events, evaluations


def run_sampled_reference(system, controller, *, h: float, n_total: int, reference: np.ndarray, disturbance: np.ndarray,
                          offset: np.ndarray, x0: np.ndarray, limits, rows: np.ndarray, speed_row: np.ndarray,
                          rtol: float = 1e-10, atol: float = 1e-14, method: str = "DOP853", record_every: int = 1,
                          name: str = "run") -> Records:
    """A sampled controller (or none: the reference is the command, held over each sample) on
    ``system``, the plant integrated between the samples by ``solve_ivp`` with events."""
    from ..control.cascade import INTERNALS, PARAMETERS, STATE, cascade_tick, record_internals
    from ..control.limits import command_limits

    start = time.perf_counter()
    n = len(system.states)
    n_w = 1 + disturbance.shape[1]
    if controller is not None:
        params, state = controller.parameters(), controller.initial_state(x0)
        delay_line = np.zeros(controller.delay)
    else:
        params, state, delay_line = np.zeros(1, PARAMETERS).view(np.recarray), np.zeros(1, STATE).view(np.recarray), np.zeros(0)
    p, st, lim = params[0], state[0], limits[0]
    x = np.array(x0, dtype=float)
    modes = system.initial_modes(x, np.zeros(n_w))
    n_rec = n_total // record_every + 1
    x_rec, w_rec = np.zeros((n_rec, n)), np.zeros((n_rec, n_w))
    m_rec = np.zeros((n_rec, len(modes)), dtype=np.int64)
    c_rec = np.zeros((n_rec, len(INTERNALS)))
    events = evaluations = 0
    for k in range(n_total + 1):
        lo, hi = command_limits(lim, float(speed_row @ x))
        if controller is not None:
            command = cascade_tick(p, st, delay_line, k, float(rows[0] @ x), float(rows[1] @ x), float(rows[2] @ x), lo, hi,
                                   reference[k, 0], reference[k, 1], reference[k, 2], offset[k], math.nan, math.nan)
        else:
            st.command_unsaturated = reference[k, 0] + offset[k]
            command = st.command = min(max(st.command_unsaturated, lo), hi)
        w = np.concatenate(([command], disturbance[k]))
        crossed = system.guard_excess(x, w, modes) > 0  # a held element that cannot hold the new inputs slips now
        if crossed.any():
            modes, x = system.settle(x, w, modes, crossed)
            events += 1
        if k % record_every == 0:
            row = k // record_every
            x_rec[row], w_rec[row], m_rec[row] = x, w, modes
            record_internals(st, c_rec[row])
        if k == n_total:
            break
        x, modes, _, found, used = integrate(system, k * h, (k + 1) * h, x, modes,
                                             lambda t, z, m, w=w: system.rhs(t, z, w, m), lambda t, z, w=w: w,
                                             n=n, rtol=rtol, atol=atol, method=method, name=name,
                                             jacobian=getattr(system, "jacobian", None))
        events += found
        evaluations += used
    return Records(np.arange(0, n_total + 1, record_every) * h, x_rec, w_rec, m_rec, c_rec,
                        np.ascontiguousarray(reference[::record_every]), evaluations, events,
                        f"reference: {method} (rtol {rtol:g}, atol {atol:g}) between samples, events by solve_ivp",
                        time.perf_counter() - start)


def run_continuous(system, controller, *, duration: float, reference, disturbances, x0: np.ndarray, limits, rows: np.ndarray,
                   speed_row: np.ndarray, input_names: tuple[str, ...], rtol: float, atol: float, method: str,
                   output_step: float | None, name: str = "run") -> Records:
    """A continuous controller (or none) on ``system``: one variable-step integration with the
    cascade's integrators as extra states, restarted at every mode event. ``reference`` and the
    disturbance signals are sampled wherever the integrator asks."""
    from ..control.cascade import INTERNALS, PARAMETERS, STATE, cascade_law, record_internals
    from ..control.limits import command_limits

    start = time.perf_counter()
    n = len(system.states)
    n_w = 1 + len(input_names)
    extra = 2 if controller is not None else 0
    if controller is not None:
        params, state = controller.parameters(), controller.initial_state(x0)
    else:
        params, state = np.zeros(1, PARAMETERS).view(np.recarray), np.zeros(1, STATE).view(np.recarray)
    p, st, lim = params[0], state[0], limits[0]
    step = output_step or duration / 2000
    grid = np.linspace(0.0, duration, int(round(duration / step)) + 1)

    def signals_at(t: float):
        tt = np.array([t])
        r = [c[0] for c in reference.sample(tt)]
        d = np.zeros(len(input_names))
        off = 0.0
        for target, signal in disturbances:
            value = signal.sample(tt)[0][0]
            if target == "command":
                off += value
            else:
                d[input_names.index(target)] += value
        return r, d, off

    def law(t: float, z: np.ndarray):
        """(inputs w, integrator rates) at state z; leaves the internals in ``st``."""
        x = z[:n]
        r, d, off = signals_at(t)
        lo, hi = command_limits(lim, float(speed_row @ x))
        if controller is None:
            st.command_unsaturated = r[0] + off
            command = st.command = min(max(st.command_unsaturated, lo), hi)
            return np.concatenate(([command], d)), np.zeros(0)
        st.speed_integrator, st.current_integrator = z[n], z[n + 1]
        command = cascade_law(p, st, float(rows[0] @ x), float(rows[1] @ x), float(rows[2] @ x), lo, hi, r[0], r[1], r[2],
                              off, True, True, True, math.nan, math.nan)
        return np.concatenate(([command], d)), np.array([st.speed_rate, st.current_rate])

    def derivative(t, z, modes):
        w, rates = law(t, z)
        return np.concatenate((system.rhs(t, z[:n], w, modes), rates))

    z0 = np.concatenate((np.asarray(x0, float), np.zeros(extra)))
    w0, _ = law(0.0, z0)
    modes = system.initial_modes(z0[:n], w0)  # with the inputs at t = 0
    _, _, pieces, events, evaluations = integrate(system, 0.0, duration, z0, modes, derivative, lambda t, z: law(t, z)[0],
                                                  n=n, rtol=rtol, atol=atol, method=method, t_eval=grid, max_step=step,
                                                  name=name)
    t_all = np.concatenate([piece[0] for piece in pieces])
    z_all = np.vstack([piece[1] for piece in pieces])
    m_all = np.vstack([piece[2] for piece in pieces]).astype(np.int64)
    keep = np.concatenate(([True], np.diff(t_all) > 0))
    t_all, z_all, m_all = t_all[keep], z_all[keep], m_all[keep]
    integration_seconds = time.perf_counter() - start
    w_rec = np.zeros((len(t_all), n_w))
    c_rec = np.zeros((len(t_all), len(INTERNALS)))
    r_rec = np.zeros((len(t_all), 3))
    for i, (ti, zi) in enumerate(zip(t_all, z_all)):
        w_rec[i], _ = law(ti, zi)
        record_internals(st, c_rec[i])
        r_rec[i] = signals_at(ti)[0]
    return Records(t_all, np.ascontiguousarray(z_all[:, :n]), w_rec, m_all, c_rec, r_rec, evaluations, events,
                        f"variable-step {method} (rtol {rtol:g}, atol {atol:g}), restarted at mode events",
                        integration_seconds)
