"""The compiled sampled-data loop: the discrete controller and the continuous plant, sample by sample.

Compiled with numba when it is installed (see :mod:`._jit`); without it the same functions run as
plain Python, correct but ~100x slower. The inputs are grouped in named tuples of arrays
(:data:`Settings`, :data:`PlantArrays`, :class:`~mechsim.models.elements.ElementTables`,
:data:`ModeTables`, :data:`Control`, :data:`Signals`, :data:`Work`, :data:`RecordArrays`), filled by
:mod:`mechsim.solvers.sampled`. Nothing here knows an element kind: elements are read through
their generated tables (affine force per mode, held modes, guards and their targets, power laws).

Each sample k: the controller (:func:`mechsim.control.cascade.cascade_tick`) computes the command
from the measurements at t_k; a held element that cannot hold the new inputs slips at once; the
state, inputs and modes are recorded; then the plant is propagated over the sample with the
command held (zero-order hold):

* exact (piecewise-linear plants): ``x+ = Phi_m x + Gamma_m w + gamma_m`` for the mode m of the
  elements. If a guard of the mode does not hold at the end of the sample (a velocity reversed, a
  backlash contact closed or opened, a held contact broke away), the sample is redone by
  :func:`advance_exact`: the event is located by bisection on the exact solution (maps over
  h / 2^l, l = levels .. 0), the modes switched there and the rest of the sample propagated in the
  new modes. The maps of a mode are built the first time the loop enters it: the loop returns
  :data:`NEED_TABLES` with the mode's key, the caller builds them and calls again (the work
  arrays remember where the loop stood);
* RK4 (plants with smooth elements): sub-steps, with events located by bisection.

Why the functions unpack the named tuples into local arrays at their top and pass arrays to the
inlined helpers: every access of an array in a named tuple, and every view of a row, costs numba
a reference count increment and decrement, and in a loop with branches its pruning pass cannot
remove them (measured: the 5M4S axis tick went from ~60 ns to ~900 ns when the helpers took the
tuples). The tuples are the interface; inside, arrays.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..control.cascade import cascade_tick, record_internals
from ..control.limits import command_limits
from ..models.elements import HOLD_MARGIN, Quantity
from ._jit import HAVE_NUMBA, inline_jit, jit, ticks_jit

Settings = namedtuple("Settings", ["h", "n_total", "record_every", "levels", "exact", "substeps", "control"])
Settings.__doc__ = """Scalars of a run: sample period h [s], the last tick n_total, record every n-th tick, event
location levels (h / 2^levels), exact (1: zero-order-hold maps) or RK4 (0), RK4 sub-steps per sample,
control (1: cascade, 0: the reference is the command)."""
PlantArrays = namedtuple("PlantArrays", ["a", "b"])
PlantArrays.__doc__ = """x' = a x + b w (+ element forces)."""
ModeTables = namedtuple("ModeTables", ["keys", "maps", "affine", "hold"])
ModeTables.__doc__ = """Hold maps of the modes built so far, slot by slot (capacity C): keys (C,) the mode key of each
slot (-1 free); maps (C, L+1, n + n_w, n) = [Phi, Gamma] transposed and affine (C, L+1, n): the map over
h / 2^(L - l) is x+ = maps[l].T @ [x, w] + affine[l]; hold (C, E, n + n_w + 1) the holding-force rows of
held elements, phi_req = -hold @ [x, w, 1]."""
Control = namedtuple("Control", ["params", "state", "delay_line", "limits", "rows", "speed_row"])
Control.__doc__ = """The cascade's PARAMETERS and STATE records (arrays of one), its delay line, the drive's LIMITS
record, the measurement rows (3, n: position, speed reading, current) and the actuator speed row."""
Signals = namedtuple("Signals", ["reference", "disturbance", "offset"])
Signals.__doc__ = """On the ticks: reference (count, 3: value, rate, acceleration), disturbance inputs (count, n_d),
command offset (count,)."""
Work = namedtuple("Work", ["xw", "xn", "mode", "locked", "status", "holding", "mask"])
Work.__doc__ = """The loop's state between calls: xw = [x, w], xn the next state, element modes, locked (1: a
chattering held element kept held for the rest of a sample), status (int64, the W_* entries); and
scratch: holding (E or 1,) holding forces, mask (E or 1,) int64 crossed guards."""
RecordArrays = namedtuple("RecordArrays", ["xw", "modes", "internals"])
RecordArrays.__doc__ = """Every recorded tick: [x, w], element modes, controller internals (INTERNALS)."""

# what ended a call of run_loop
DONE, NEED_TABLES, CHATTER, NOT_FINITE = 0, 1, 2, 3
# where a tick stands (Work.status[W_PHASE])
PHASE_CONTROL, PHASE_RECORD, PHASE_PROPAGATE, PHASE_EVENTS = 0, 1, 2, 3
# entries of Work.status
W_PHASE, W_REMAINING, W_NEEDED, W_EVENTS, W_CHATTERED, W_EVENT_SAMPLES = range(6)
STATUS_SIZE = 6
# a held element whose stick/slip decision chatters (the holding force hovers at its limit while
# stiff parts vibrate, so events pile up at one instant) is kept held, at its limit, for the rest of
# that sample: after every ZENO_EVENTS events in one sample; more than MAX_EVENTS events: an error
ZENO_EVENTS = 8
MAX_EVENTS = 1000


@inline_jit
def _dot(row, x):
    total = 0.0
    for i in range(x.shape[0]):
        total += row[i] * x[i]
    return total


@inline_jit
def _dot_row(matrix, j, x):
    """matrix[j] @ x without creating a view."""
    total = 0.0
    for i in range(x.shape[0]):
        total += matrix[j, i] * x[i]
    return total


@inline_jit
def _dot_rows(m1, i, m2, j):
    """m1[i] @ m2[j] without views."""
    total = 0.0
    for q in range(m1.shape[1]):
        total += m1[i, q] * m2[j, q]
    return total


@inline_jit
def _find(keys, key):
    """The slot of a mode key, -1 when its tables are not built yet."""
    for slot in range(keys.shape[0]):
        if keys[slot] == key:
            return slot
        if keys[slot] < 0:
            return -1
    return -1


@inline_jit
def _key(mode, radix):
    key = 0
    for j in range(mode.shape[0]):
        key += mode[j] * radix[j]
    return key


@inline_jit
def _project(x, vel, inj, j):
    """Set element j's rate to exactly zero along its injection (it is held from now on)."""
    scale = _dot_row(vel, j, x) / _dot_rows(vel, j, inj, j)
    for i in range(x.shape[0]):
        x[i] -= inj[j, i] * scale


@jit
def rhs(x, w, mode, locked, plant, el, f, holding):
    """f = x' in the given modes; holding[j] = the holding force of each held (or locked) element."""
    a, b = plant.a, plant.b
    pos, vel, inj, smooth, law, held_modes = el.pos, el.vel, el.inj, el.smooth, el.law, el.held
    constant, position, rate = el.constant, el.position, el.rate
    n = x.shape[0]
    for i in range(n):
        total = 0.0
        for q in range(n):
            total += a[i, q] * x[q]
        for q in range(w.shape[0]):
            total += b[i, q] * w[q]
        f[i] = total
    count = mode.shape[0]
    n_held = 0
    last = -1
    for j in range(count):
        holding[j] = 0.0
        c = mode[j]
        if smooth[j] == 1:
            r = _dot_row(vel, j, x)
            phi = -law[j, 0] * abs(r) ** law[j, 1]
            if law[j, 2] != 0.0:
                phi *= 1.0 if r > 0.0 else (-1.0 if r < 0.0 else 0.0)
            if law[j, 3] != 0.0:
                phi *= _dot_row(pos, j, x)
        elif held_modes[j, c] == 1 or locked[j] == 1:
            n_held += 1
            last = j
            continue
        else:
            phi = constant[j, c] + position[j, c] * _dot_row(pos, j, x) + rate[j, c] * _dot_row(vel, j, x)
        if phi != 0.0:
            for i in range(n):
                f[i] += inj[j, i] * phi
    if n_held == 0:
        return
    if n_held == 1:  # the common case, without a linear solve
        lam = _dot_row(vel, last, f) / _dot_rows(vel, last, inj, last)
        for i in range(n):
            f[i] -= inj[last, i] * lam
        holding[last] = -lam
        return
    held = np.empty(n_held, dtype=np.int64)
    p = 0
    for j in range(count):
        if smooth[j] == 0 and (held_modes[j, mode[j]] == 1 or locked[j] == 1):
            held[p] = j
            p += 1
    rg = np.empty((n_held, n_held))
    rf = np.empty(n_held)
    for p in range(n_held):
        rf[p] = _dot_row(vel, held[p], f)
        for q in range(n_held):
            rg[p, q] = _dot_rows(vel, held[p], inj, held[q])
    lam = np.linalg.solve(rg, rf)
    for q in range(n_held):
        j = held[q]
        for i in range(n):
            f[i] -= inj[j, i] * lam[q]
        holding[j] = -lam[q]


@inline_jit
def _guard_value(quantity, sign, threshold, pos, vel, j, c, g, x, holding_j):
    """sign * q (|q| for sign 0) of guard g of element j in mode c, minus its threshold: > 0 crossed."""
    kind = quantity[j, c, g]
    if kind == Quantity.POSITION:
        q = _dot_row(pos, j, x)
    elif kind == Quantity.RATE:
        q = _dot_row(vel, j, x)
    else:
        q = holding_j
    s = sign[j, c, g]
    value = abs(q) if s == 0.0 else s * q
    return value - threshold[j, c, g]


@inline_jit
def _violations(x, mode, locked, guards, quantity, sign, threshold, pos, vel, holding, mask):
    """Mark (mask[j] = 1) every element with a crossed guard; True if any. ``holding``: the
    holding forces of the held elements at x."""
    any_crossed = False
    for j in range(mode.shape[0]):
        mask[j] = 0
        if locked[j] == 1:
            continue
        c = mode[j]
        for g in range(guards[j, c]):
            if _guard_value(quantity, sign, threshold, pos, vel, j, c, g, x, holding[j]) > 0.0:
                mask[j] = 1
                any_crossed = True
                break
    return any_crossed


@inline_jit
def _holding_from_rows(x, w, mode, smooth, held, hold, slot, holding):
    """Holding forces of the held elements from the mode's rows (O(n) each, no right-hand side)."""
    n = x.shape[0]
    n_w = w.shape[0]
    for j in range(mode.shape[0]):
        holding[j] = 0.0
        if smooth[j] == 0 and held[j, mode[j]] == 1:
            total = hold[slot, j, n + n_w]
            for i in range(n):
                total += hold[slot, j, i] * x[i]
            for i in range(n_w):
                total += hold[slot, j, n + i] * w[i]
            holding[j] = -total


@inline_jit
def _apply(maps, affine, slot, level, xw, n, out):
    """out = Phi x + Gamma w + gamma of the mode in ``slot`` over h / 2^(levels - level), with
    ``xw = [x, w]``. Column by column: the inner loop runs over the state and vectorises (measured
    52 ns against 79 ns row by row for the 5M4S axis, n = 11)."""
    for i in range(n):
        out[i] = affine[slot, level, i]
    for q in range(xw.shape[0]):
        value = xw[q]
        for i in range(n):
            out[i] += maps[slot, level, q, i] * value


@jit
def settle(x, w, mode, locked, mask, plant, el, f, holding):
    """New modes for the elements marked in ``mask``: each enters the target of its most crossed
    guard; then every held element whose holding force exceeds its limit slips the way the force
    pushes; an element held anew has its rate set to exactly zero. Works whether x lies just
    before or just after the crossing."""
    guards, quantity, sign, threshold, target = el.guards, el.quantity, el.sign, el.threshold, el.target
    pos, vel, inj, smooth, held, limit = el.pos, el.vel, el.inj, el.smooth, el.held, el.limit
    slip_positive, slip_negative = el.slip_positive, el.slip_negative
    count = mode.shape[0]
    old = mode.copy()
    for j in range(count):
        if mask[j] == 0:
            continue
        c = old[j]
        best = 0
        best_value = -np.inf
        for g in range(guards[j, c]):
            value = 0.0 if quantity[j, c, g] == Quantity.HOLDING else _guard_value(quantity, sign, threshold, pos, vel, j, c, g, x, 0.0)
            if value > best_value:
                best, best_value = g, value
        mode[j] = target[j, c, best]
    for _ in range(count + 1):
        rhs(x, w, mode, locked, plant, el, f, holding)
        slipped = False
        for j in range(count):
            if smooth[j] == 0 and held[j, mode[j]] == 1 and abs(holding[j]) > limit[j] * HOLD_MARGIN:
                mode[j] = slip_positive[j] if holding[j] < 0.0 else slip_negative[j]
                slipped = True
        if not slipped:
            break
    for j in range(count):
        if smooth[j] == 0 and held[j, mode[j]] == 1 and held[j, old[j]] == 0:
            _project(x, vel, inj, j)


@jit
def violations_now(x, w, mode, locked, plant, el, f, holding, mask):
    """Mark the elements whose guards x violates (holding forces from the right-hand side)."""
    rhs(x, w, mode, locked, plant, el, f, holding)
    return _violations(x, mode, locked, el.guards, el.quantity, el.sign, el.threshold, el.pos, el.vel, holding, mask)


@jit
def _take_event(x, w, mode, locked, plant, el, f, holding, mask, status):
    """Switch the elements whose guards x violates. Every ZENO_EVENTS events within one sample
    the chattering held elements are locked (see ZENO_EVENTS). Returns the sample's event count,
    or -1 beyond MAX_EVENTS."""
    violations_now(x, w, mode, locked, plant, el, f, holding, mask)
    settle(x, w, mode, locked, mask, plant, el, f, holding)
    status[W_EVENTS] += 1
    events = status[W_EVENTS]
    if events % ZENO_EVENTS == 0:
        smooth, held, count_of, vel, inj = el.smooth, el.held, el.count, el.vel, el.inj
        chattered = False
        for j in range(mode.shape[0]):
            if smooth[j] == 1:
                continue
            held_mode = -1
            for c in range(count_of[j]):
                if held[j, c] == 1:
                    held_mode = c
            if held_mode >= 0 and (mask[j] == 1 or held[j, mode[j]] == 1):
                mode[j] = held_mode
                locked[j] = 1
                chattered = True
                _project(x, vel, inj, j)
        if chattered:
            status[W_CHATTERED] += 1
    return -1 if events > MAX_EVENTS else events


@inline_jit
def _unlock(locked):
    for j in range(locked.shape[0]):
        locked[j] = 0


@jit
def advance_exact(x, w, mode, locked, levels, plant, el, tables, status):
    """The rest of a sample (``status[W_REMAINING]`` units of h / 2^levels) by exact
    zero-order-hold propagation with events: an event is located by bisection on the exact
    solution (descending powers of two), the modes switched just after it, and the rest
    propagated exactly in the new modes -- no integration error, event times to h / 2^levels.
    Returns DONE, NEED_TABLES (``status[W_NEEDED]``: the key; call again once built) or CHATTER."""
    keys, maps, affine, hold = tables.keys, tables.maps, tables.affine, tables.hold
    radix, smooth, held, guards, quantity, sign, threshold, pos, vel = (
        el.radix, el.smooth, el.held, el.guards, el.quantity, el.sign, el.threshold, el.pos, el.vel)
    n = x.shape[0]
    n_w = w.shape[0]
    count = mode.shape[0]
    lo = np.empty(n + n_w)  # [x, w]: the maps read both
    cand = np.empty(n)
    for i in range(n_w):
        lo[n + i] = w[i]
    f = np.empty(n)
    holding = np.empty(max(count, 1))
    mask = np.zeros(max(count, 1), dtype=np.int64)
    while status[W_REMAINING] > 0:
        remaining = status[W_REMAINING]
        slot = _find(keys, _key(mode, radix))
        if slot < 0:
            status[W_NEEDED] = _key(mode, radix)
            return NEED_TABLES
        # after an event, first the whole remaining span in the new modes (before the first event
        # the caller has already found the whole sample inconsistent)
        if status[W_EVENTS] > 0:
            for i in range(n):
                lo[i] = x[i]
            for level in range(levels, -1, -1):
                if remaining & (np.int64(1) << level):
                    _apply(maps, affine, slot, level, lo, n, cand)
                    for i in range(n):
                        lo[i] = cand[i]
            _holding_from_rows(lo[:n], w, mode, smooth, held, hold, slot, holding)
            if not _violations(lo[:n], mode, locked, guards, quantity, sign, threshold, pos, vel, holding, mask):
                for i in range(n):
                    x[i] = lo[i]
                status[W_REMAINING] = 0
                break
        # bisection: the largest number of units after which every guard still holds
        for i in range(n):
            lo[i] = x[i]
        done = np.int64(0)
        for level in range(levels, -1, -1):
            step = np.int64(1) << level
            if done + step < remaining:
                _apply(maps, affine, slot, level, lo, n, cand)
                _holding_from_rows(cand, w, mode, smooth, held, hold, slot, holding)
                if not _violations(cand, mode, locked, guards, quantity, sign, threshold, pos, vel, holding, mask):
                    for i in range(n):
                        lo[i] = cand[i]
                    done += step
        # one unit more crosses the guard: switch there
        _apply(maps, affine, slot, 0, lo, n, cand)
        for i in range(n):
            x[i] = cand[i]
        status[W_REMAINING] = remaining - done - 1
        if _take_event(x, w, mode, locked, plant, el, f, holding, mask, status) < 0:
            return CHATTER
    _unlock(locked)
    return DONE


@jit
def _rk4(x, w, mode, locked, dt, plant, el, out, k1, k2, k3, k4, tmp, holding):
    n = x.shape[0]
    rhs(x, w, mode, locked, plant, el, k1, holding)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k1[i]
    rhs(tmp, w, mode, locked, plant, el, k2, holding)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k2[i]
    rhs(tmp, w, mode, locked, plant, el, k3, holding)
    for i in range(n):
        tmp[i] = x[i] + dt * k3[i]
    rhs(tmp, w, mode, locked, plant, el, k4, holding)
    for i in range(n):
        out[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@jit
def advance_rk4(x, w, mode, locked, span, substeps, plant, el, status):
    """Integrate ``span`` seconds with RK4 sub-steps, locating mode events by bisection.
    Returns DONE or CHATTER."""
    n = x.shape[0]
    count = mode.shape[0]
    xn = np.empty(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    f = np.empty(n)
    holding = np.empty(max(count, 1))
    mask = np.zeros(max(count, 1), dtype=np.int64)
    step = span / substeps
    t = 0.0
    while t < span * (1.0 - 1e-12):  # what is left after the last step is rounding, not a step
        dt = min(step, span - t)
        _rk4(x, w, mode, locked, dt, plant, el, xn, k1, k2, k3, k4, tmp, holding)
        if count == 0 or not violations_now(xn, w, mode, locked, plant, el, f, holding, mask):
            for i in range(n):
                x[i] = xn[i]
            t += dt
            continue
        lo = 0.0
        hi = dt
        for _ in range(60):  # 60 halvings reach the 1e-13 relative resolution below from any start
            mid = 0.5 * (lo + hi)
            _rk4(x, w, mode, locked, mid, plant, el, xn, k1, k2, k3, k4, tmp, holding)
            if not violations_now(xn, w, mode, locked, plant, el, f, holding, mask):
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-13 * span:  # event time to ~100 x machine precision of the sample
                break
        _rk4(x, w, mode, locked, hi, plant, el, xn, k1, k2, k3, k4, tmp, holding)
        for i in range(n):
            x[i] = xn[i]
        t += hi
        if _take_event(x, w, mode, locked, plant, el, f, holding, mask, status) < 0:
            return CHATTER
    _unlock(locked)
    return DONE


# why a stretch of fast ticks stopped (see _ticks)
TICKS_DONE, TICKS_NEED_TABLES, TICKS_CHECK_HELD, TICKS_EVENT, TICKS_RK4, TICKS_NOT_FINITE = range(6)


@ticks_jit
def _ticks(k_start, k_stop, settings, el, tables, control, signals, work, records):
    """Ticks from k_start while nothing happens: (why it stopped, at which tick).

    Only inlined functions are called in here: a call site of a compiled function that takes the
    named tuples keeps their arrays referenced around the loop (measured: one such call site,
    never reached, made the 5M4S tick several times slower)."""
    keys, maps, affine, hold = tables.keys, tables.maps, tables.affine, tables.hold
    radix, smooth, held, guards, quantity, sign, threshold, pos, vel = (
        el.radix, el.smooth, el.held, el.guards, el.quantity, el.sign, el.threshold, el.pos, el.vel)
    params, state, delay_line, limits, rows, speed_row = (
        control.params, control.state, control.delay_line, control.limits, control.rows, control.speed_row)
    reference, disturbance, offset = signals.reference, signals.disturbance, signals.offset
    xw, xn, mode, locked, status = work.xw, work.xn, work.mode, work.locked, work.status
    holding, mask = work.holding, work.mask
    rec_xw, rec_modes, rec_internals = records.xw, records.modes, records.internals
    exact, levels, record_every, n_total, closed = settings.exact, settings.levels, settings.record_every, settings.n_total, settings.control
    n = xn.shape[0]
    n_q = xw.shape[0]
    n_w = n_q - n
    count = mode.shape[0]
    x = xw[:n]
    w = xw[n:]
    p = params[0]
    st = state[0]
    lim = limits[0]
    k = k_start
    while k < k_stop:
        if status[W_PHASE] == PHASE_CONTROL:
            # the command applied over sample k, within the drive's limits at the current speed
            lo, hi = command_limits(lim, _dot(speed_row, x))
            if closed == 1:
                w[0] = cascade_tick(p, st, delay_line, k, _dot_row(rows, 0, x), _dot_row(rows, 1, x), _dot_row(rows, 2, x),
                                    lo, hi, reference[k, 0], reference[k, 1], reference[k, 2], offset[k], np.nan, np.nan)
            else:  # open loop: the reference is the command
                u = reference[k, 0] + offset[k]
                st.command_unsaturated = u
                st.command = min(max(u, lo), hi)
                w[0] = st.command
            for i in range(1, n_w):
                w[i] = disturbance[k, i - 1]
            status[W_PHASE] = PHASE_RECORD
            # the inputs jump at the sample instant: a held element that cannot hold them slips now
            any_held = False
            for j in range(count):
                if smooth[j] == 0 and held[j, mode[j]] == 1:
                    any_held = True
            if any_held:
                slot = _find(keys, _key(mode, radix)) if exact == 1 else -1
                if slot < 0:  # no holding rows at hand: the caller checks with the right-hand side
                    return TICKS_CHECK_HELD, k
                _holding_from_rows(x, w, mode, smooth, held, hold, slot, holding)
                if _violations(x, mode, locked, guards, quantity, sign, threshold, pos, vel, holding, mask):
                    return TICKS_CHECK_HELD, k
        if status[W_PHASE] == PHASE_RECORD:
            if k % record_every == 0:
                row = k // record_every
                for i in range(n_q):
                    rec_xw[row, i] = xw[i]
                for j in range(count):
                    rec_modes[row, j] = mode[j]
                rec_internals[row, 0] = st.position_measured
                rec_internals[row, 1] = st.speed_setpoint
                rec_internals[row, 2] = st.speed_measured
                rec_internals[row, 3] = st.speed_integrator
                rec_internals[row, 4] = st.command_unsaturated
                rec_internals[row, 5] = st.current_setpoint
            if k == n_total:
                status[W_PHASE] = PHASE_CONTROL
                return TICKS_DONE, k + 1
            status[W_PHASE] = PHASE_PROPAGATE
        if exact == 0:
            return TICKS_RK4, k
        # exact: the whole sample in the current modes, accepted if every guard holds at its end
        status[W_EVENTS] = 0
        slot = _find(keys, _key(mode, radix))
        if slot < 0:
            return TICKS_NEED_TABLES, k
        _apply(maps, affine, slot, levels, xw, n, xn)
        if count > 0:
            _holding_from_rows(xn, w, mode, smooth, held, hold, slot, holding)
            if _violations(xn, mode, locked, guards, quantity, sign, threshold, pos, vel, holding, mask):
                return TICKS_EVENT, k
        total = 0.0
        for i in range(n):
            x[i] = xn[i]
            total += x[i]
        if not math.isfinite(total):  # a NaN or inf anywhere makes the sum non-finite
            return TICKS_NOT_FINITE, k
        status[W_PHASE] = PHASE_CONTROL
        k += 1
    return TICKS_DONE, k


@jit
def run_loop(k_start, k_stop, settings, plant, el, tables, control, signals, work, records):
    """Advance the closed loop over ticks k_start .. k_stop-1, recording every
    ``settings.record_every`` ticks; tick ``settings.n_total`` (the end) is recorded, not propagated.
    The ticks run in :func:`_ticks`; the rare work (events, slips at a sample instant, RK4 samples)
    is done here. Returns (status, tick, events): DONE, NEED_TABLES (build
    ``work.status[W_NEEDED]`` and call again from ``tick``), CHATTER or NOT_FINITE (at ``tick``)."""
    n = plant.a.shape[0]
    count = work.mode.shape[0]
    x = work.xw[:n]
    w = work.xw[n:]
    mode = work.mode
    locked = work.locked
    status = work.status
    f = np.empty(n)
    holding = np.empty(max(count, 1))
    mask = np.zeros(max(count, 1), dtype=np.int64)
    events = 0
    k = k_start
    while k < k_stop:
        if status[W_PHASE] != PHASE_EVENTS:
            why, k = _ticks(k, k_stop, settings, el, tables, control, signals, work, records)
            if why == TICKS_DONE:
                return DONE, k, events
            if why == TICKS_NOT_FINITE:
                return NOT_FINITE, k, events
            if why == TICKS_NEED_TABLES:
                status[W_NEEDED] = _key(mode, el.radix)
                return NEED_TABLES, k, events
            if why == TICKS_CHECK_HELD:  # tick k stopped after its controller: settle the modes, then go on
                if violations_now(x, w, mode, locked, plant, el, f, holding, mask):
                    settle(x, w, mode, locked, mask, plant, el, f, holding)
                    events += 1
                continue
            if why == TICKS_RK4:
                status[W_EVENTS] = 0
                if advance_rk4(x, w, mode, locked, settings.h, settings.substeps, plant, el, status) != DONE:
                    return CHATTER, k, events
                events += status[W_EVENTS]
            else:  # TICKS_EVENT: the sample crosses a guard
                status[W_EVENT_SAMPLES] += 1
                status[W_REMAINING] = np.int64(1) << settings.levels
                status[W_PHASE] = PHASE_EVENTS
        if status[W_PHASE] == PHASE_EVENTS:
            before = status[W_EVENTS]
            outcome = advance_exact(x, w, mode, locked, settings.levels, plant, el, tables, status)
            events += status[W_EVENTS] - before
            if outcome == NEED_TABLES:
                return NEED_TABLES, k, events
            if outcome == CHATTER:
                return CHATTER, k, events
        total = 0.0
        for i in range(n):
            total += x[i]
        if not math.isfinite(total):
            return NOT_FINITE, k, events
        status[W_PHASE] = PHASE_CONTROL
        k += 1
    return DONE, k, events
