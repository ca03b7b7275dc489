"""The sampled-data loop: discrete cascade controller + continuous plant, one sample at a time.

Compiled with numba when it is installed (``cache=True``: compiled once per machine, then
loaded); without numba the same functions run as plain Python, correct but ~100x slower.
Everything here works on flat float64/int64 arrays; the layout of the parameter vectors is
defined by the index constants below and filled by :mod:`mechsim.analysis.simulate`.

Plant propagation over one sample of length h with the command held (zero-order hold):

* exact: ``x+ = Phi_m x + Gamma_m w + gamma_m`` for the current mode m of the piecewise-linear
  elements (tables from :mod:`mechsim.analysis._discrete`). :func:`_ticks` runs samples while
  every guard row of the mode holds at the end of the sample; when one does not (a velocity
  reversed, a backlash contact closed or opened, a stuck contact broke away), :func:`run_loop`
  redoes that sample with :func:`advance_exact`: the event is located by bisection on the exact
  solution, the mode switched there and the rest of the sample propagated in the new mode (or,
  for plants with too many modes for the per-level tables, with RK4 sub-steps and bisection);
* RK4: always sub-steps (plants with smooth non-linear elements), with the same event logic.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import HAVE_NUMBA
from ._jit import jit as _jit

# Small helpers: LLVM inlines them (a call of a compiled function taking arrays costs reference
# counting per array argument, measured at ~230 ns per call here, so nothing hot calls one).
_inline = _jit

# element kinds (same numbers as mechsim.models.plant)
COULOMB, BACKLASH, END_STOP, POWER_DAMPER, COMMUTATION = 0, 1, 2, 3, 4
# A Coulomb contact whose stick/slip decision chatters (the force hovers at the breakaway limit
# while stiff parts vibrate, so events pile up at one instant) is held stuck, its friction
# saturated at the limit, for the rest of that sample: LOCKED. Counted and reported.
LOCKED = 3
ZENO_EVENTS = 8
# A stuck contact breaks away when the holding force exceeds the static friction by HOLD_MARGIN:
# decisions at the limit then agree whatever path of rounding computed the state (~1e-15).
from ._discrete import HOLD_MARGIN  # noqa: E402

# integer parameters
I_CONTROL, I_HAS_POS, I_N_POS, I_N_SPD, I_SPEED_MODE, I_STRUCT, I_AW, I_HAS_CUR, I_N_CUR = range(9)
I_DELAY, I_LIMIT_KIND, I_USE_ZOH, I_NSUB, I_REC_EVERY, I_N_TOTAL, I_LEVELS, I_EXACT_EVENTS = range(9, 17)
N_INT_PARAMS = 17
# float parameters
F_H, F_KV, F_KFFV, F_KFFA, F_VMAX, F_RES, F_KP, F_KI_STEP, F_T_SPD = range(9)
F_KPC, F_KIC_STEP, F_IMAX, F_CMD_MAX, F_U, F_R, F_KE = range(9, 16)
N_FLOAT_PARAMS = 16
# controller state
S_VSET, S_I, S_IC, S_ISET, S_Y1, S_Y2, S_CMD, S_CMD_RAW, S_VMEAS, S_YPOS, S_VERR = range(11)
N_STATE = 11
# recorded controller internals (the reference is not recorded: the caller has it on the grid; the
# applied command is column n of the [x, w] record)
INTERNAL_NAMES = ("position_measured", "speed_setpoint", "speed_measured", "speed_integrator", "command_unsaturated",
                  "current_setpoint")
N_INTERNAL = len(INTERNAL_NAMES)


@_inline
def _dot_rows(m1, i, m2, j):
    """m1[i] @ m2[j] without views."""
    total = 0.0
    for q in range(m1.shape[1]):
        total += m1[i, q] * m2[j, q]
    return total


@_inline
def _dot_row(matrix, j, x):
    """matrix[j] @ x without creating a view (views cost reference counting in the hot loop)."""
    total = 0.0
    for i in range(x.shape[0]):
        total += matrix[j, i] * x[i]
    return total


@_inline
def element_force(kind, code, el_par, j, s, r):
    """Generalised force of element j (0 for a stuck Coulomb contact: it is the holding force)."""
    par0 = el_par[j, 0]
    par1 = el_par[j, 1]
    par2 = el_par[j, 2]
    par3 = el_par[j, 3]
    if kind == COULOMB:
        if code == 1:
            return -par0
        if code == 2:
            return par0
        return 0.0
    if kind == BACKLASH:
        if code == 1:
            return -(par0 * (s - par2) + par1 * r)
        if code == 2:
            return -(par0 * (s + par2) + par1 * r)
        return 0.0
    if kind == END_STOP:
        if code == 1:
            return -(par0 * (s - par3) + par1 * r)
        if code == 2:
            return -(par0 * (s - par2) + par1 * r)
        return 0.0
    if kind == POWER_DAMPER:
        if r > 0.0:
            return -par0 * r ** par1
        if r < 0.0:
            return par0 * (-r) ** par1
        return 0.0
    if kind == COMMUTATION:
        return -par0 * abs(r) * s
    return 0.0


@_jit
def rhs(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq):
    """f = x' for the current modes; phireq[j] = holding force of each stuck Coulomb contact."""
    n = x.shape[0]
    for i in range(n):
        total = 0.0
        for k in range(n):
            total += a[i, k] * x[k]
        for k in range(w.shape[0]):
            total += b[i, k] * w[k]
        f[i] = total
    n_el = el_kind.shape[0]
    n_stuck = 0
    last = -1
    for j in range(n_el):
        phireq[j] = 0.0
        if el_kind[j] == COULOMB and (mode[j] == 0 or mode[j] == LOCKED):
            n_stuck += 1
            last = j
            continue
        phi = element_force(el_kind[j], mode[j], el_par, j, _dot_row(el_pos, j, x), _dot_row(el_vel, j, x))
        if phi != 0.0:
            for i in range(n):
                f[i] += el_inj[j, i] * phi
    if n_stuck == 0:
        return
    if n_stuck == 1:  # the common case, without allocating
        lam = _dot_row(el_vel, last, f) / _dot_rows(el_vel, last, el_inj, last)
        for i in range(n):
            f[i] -= el_inj[last, i] * lam
        phireq[last] = -lam
        return
    stuck = np.empty(n_stuck, dtype=np.int64)
    c = 0
    for j in range(n_el):
        if el_kind[j] == COULOMB and (mode[j] == 0 or mode[j] == LOCKED):
            stuck[c] = j
            c += 1
    rg = np.empty((n_stuck, n_stuck))
    rf = np.empty(n_stuck)
    for p in range(n_stuck):
        rf[p] = _dot_row(el_vel, stuck[p], f)
        for q in range(n_stuck):
            rg[p, q] = _dot_rows(el_vel, stuck[p], el_inj, stuck[q])
    lam = np.linalg.solve(rg, rf)
    for q in range(n_stuck):
        j = stuck[q]
        for i in range(n):
            f[i] -= el_inj[j, i] * lam[q]
        phireq[j] = -lam[q]


@_inline
def quick_check_sparse(x, mode, el_kind, el_par, sp_i, sp_v, sp_n):
    """0: every element consistent with its mode; 1: some guard violated; 2: only a stuck
    contact's holding force remains to be checked (:func:`hold_check`). Row 2j of the sparse
    rows is element j's position row, row 2j+1 its rate row."""
    result = 0
    for j in range(el_kind.shape[0]):
        kind = el_kind[j]
        code = mode[j]
        if kind == COULOMB:
            if code == 0:
                result = 2
            elif code != LOCKED:
                row = 2 * j + 1
                r = 0.0
                for p in range(sp_n[row]):
                    r += sp_v[row, p] * x[sp_i[row, p]]
                if (code == 1 and r < 0.0) or (code == 2 and r > 0.0):
                    return 1
        elif kind == BACKLASH or kind == END_STOP:
            row = 2 * j
            s = 0.0
            for p in range(sp_n[row]):
                s += sp_v[row, p] * x[sp_i[row, p]]
            if kind == BACKLASH:
                half = el_par[j, 2]
                if (code == 0 and abs(s) > half) or (code == 1 and s < half) or (code == 2 and s > -half):
                    return 1
            else:
                if code == 0 and (s > el_par[j, 3] or s < el_par[j, 2]):
                    return 1
                if (code == 1 and s < el_par[j, 3]) or (code == 2 and s > el_par[j, 2]):
                    return 1
    return result


@_jit
def violated(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask):
    """Mark (mask[j] = 1) every piecewise-linear element inconsistent with its mode at x; True if any."""
    any_bad = False
    need_hold = False
    for j in range(el_kind.shape[0]):
        mask[j] = 0
        kind = el_kind[j]
        code = mode[j]
        if kind == COULOMB:
            if code == 0:
                need_hold = True
            elif code != LOCKED:
                r = _dot_row(el_vel, j, x)
                if (code == 1 and r < 0.0) or (code == 2 and r > 0.0):
                    mask[j] = 1
        elif kind == BACKLASH:
            s = _dot_row(el_pos, j, x)
            half = el_par[j, 2]
            if (code == 0 and abs(s) > half) or (code == 1 and s < half) or (code == 2 and s > -half):
                mask[j] = 1
        elif kind == END_STOP:
            s = _dot_row(el_pos, j, x)
            if code == 0 and (s > el_par[j, 3] or s < el_par[j, 2]):
                mask[j] = 1
            elif (code == 1 and s < el_par[j, 3]) or (code == 2 and s > el_par[j, 2]):
                mask[j] = 1
        if mask[j] == 1:
            any_bad = True
    if need_hold:
        rhs(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq)
        for j in range(el_kind.shape[0]):
            if el_kind[j] == COULOMB and mode[j] == 0 and abs(phireq[j]) > el_par[j, 1] * HOLD_MARGIN:
                mask[j] = 1
                any_bad = True
    return any_bad


@_jit
def guards_ok(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask):
    """True when every piecewise-linear element is consistent with its mode at state x."""
    return not violated(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask)


@_jit
def switch_modes(x, w, mode, mask, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq):
    """New modes for the elements marked in ``mask`` (their guard was crossed), then settle
    stick/slip: a contact sticks if the static friction can hold it, else it slides the way the
    unbalanced force pushes. Works whether x lies just before or just after the crossing."""
    n_el = el_kind.shape[0]
    old = mode.copy()
    for j in range(n_el):
        if mask[j] == 0:
            continue
        kind = el_kind[j]
        code = old[j]
        if kind == BACKLASH:
            mode[j] = 0 if code != 0 else (1 if _dot_row(el_pos, j, x) > 0.0 else 2)
        elif kind == END_STOP:
            middle = 0.5 * (max(el_par[j, 2], -1e300) + min(el_par[j, 3], 1e300))
            mode[j] = 0 if code != 0 else (1 if _dot_row(el_pos, j, x) > middle else 2)
        elif kind == COULOMB:
            mode[j] = 0  # a sliding contact whose velocity reached zero tries to stick; a stuck one is re-decided
    for _ in range(n_el + 1):
        rhs(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq)
        released = False
        for j in range(n_el):
            if el_kind[j] == COULOMB and mode[j] == 0 and abs(phireq[j]) > el_par[j, 1] * HOLD_MARGIN:
                mode[j] = 1 if phireq[j] < 0.0 else 2
                released = True
        if not released:
            break
    # a contact that sticks now has exactly zero relative velocity
    for j in range(n_el):
        if el_kind[j] == COULOMB and mode[j] == 0 and old[j] != 0:
            r = _dot_row(el_vel, j, x)
            scale = r / _dot_rows(el_vel, j, el_inj, j)
            for i in range(x.shape[0]):
                x[i] -= el_inj[j, i] * scale


@_jit
def initial_modes_of(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par):
    """Set ``mode`` to the modes consistent with state x and inputs w: a contact at rest sticks if
    the static friction can hold it, a backlash or end stop is in contact where it overlaps.
    (Leaves x as it is: nothing that slides is made to stick here.)"""
    n = x.shape[0]
    n_el = el_kind.shape[0]
    for j in range(n_el):
        s = 0.0
        r = 0.0
        for i in range(n):
            s += el_pos[j, i] * x[i]
            r += el_vel[j, i] * x[i]
        kind = el_kind[j]
        if kind == COULOMB:
            mode[j] = 1 if r > 0.0 else (2 if r < 0.0 else 0)
        elif kind == BACKLASH:
            mode[j] = 1 if s >= el_par[j, 2] else (2 if s <= -el_par[j, 2] else 0)
        elif kind == END_STOP:
            mode[j] = 1 if s >= el_par[j, 3] else (2 if s <= el_par[j, 2] else 0)
        else:
            mode[j] = 0
    f = np.empty(n)
    phireq = np.empty(max(n_el, 1))
    mask = np.zeros(max(n_el, 1), dtype=np.int64)
    switch_modes(x, w, mode, mask, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq)


@_jit
def _rk4(x, w, mode, dt, a, b, el_kind, el_pos, el_vel, el_inj, el_par, out, k1, k2, k3, k4, tmp, phireq):
    n = x.shape[0]
    rhs(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, k1, phireq)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k1[i]
    rhs(tmp, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, k2, phireq)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k2[i]
    rhs(tmp, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, k3, phireq)
    for i in range(n):
        tmp[i] = x[i] + dt * k3[i]
    rhs(tmp, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, k4, phireq)
    for i in range(n):
        out[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@_jit
def advance_rk4(x, w, mode, span, nsub, a, b, el_kind, el_pos, el_vel, el_inj, el_par, stats):
    """Integrate ``span`` seconds with RK4 sub-steps, locating mode events by bisection.

    Returns the number of events, or -1 if more than 1000 events happen in one call (chattering)."""
    n = x.shape[0]
    n_el = el_kind.shape[0]
    xn = np.empty(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    f = np.empty(n)
    phireq = np.empty(max(n_el, 1))
    mask = np.zeros(max(n_el, 1), dtype=np.int64)
    step = span / nsub
    t = 0.0
    events = 0
    while t < span * (1.0 - 1e-12):
        dt = min(step, span - t)
        _rk4(x, w, mode, dt, a, b, el_kind, el_pos, el_vel, el_inj, el_par, xn, k1, k2, k3, k4, tmp, phireq)
        if n_el == 0 or guards_ok(xn, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask):
            x[:] = xn
            t += dt
            continue
        lo = 0.0
        hi = dt
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            _rk4(x, w, mode, mid, a, b, el_kind, el_pos, el_vel, el_inj, el_par, xn, k1, k2, k3, k4, tmp, phireq)
            if guards_ok(xn, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask):
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-13 * span:
                break
        _rk4(x, w, mode, hi, a, b, el_kind, el_pos, el_vel, el_inj, el_par, xn, k1, k2, k3, k4, tmp, phireq)
        x[:] = xn
        t += hi
        events = _take_event(x, w, mode, events, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask, stats)
        if events < 0:
            return -1
    _unlock(mode)
    return events


@_jit
def _take_event(x, w, mode, events, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask, stats):
    """Switch the elements whose guards x violates; the event count after it, -1 when the modes
    chatter (more than 1000 events in one sample). Shared by the exact and the RK4 paths."""
    violated(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask)
    switch_modes(x, w, mode, mask, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq)
    events += 1
    if events % ZENO_EVENTS == 0:  # many stick/slip decisions within one sample: friction chatter
        _lock_chattering(x, mode, mask, el_kind, el_vel, el_inj, stats)
    return -1 if events > 1000 else events


@_jit
def _lock_chattering(x, mode, mask, el_kind, el_vel, el_inj, stats):
    """Hold the chattering Coulomb contacts stuck (saturated) for the rest of the sample: those
    stuck now or just switched. Backlash and end stops keep their events."""
    locked = False
    for j in range(el_kind.shape[0]):
        if el_kind[j] == COULOMB and (mask[j] == 1 or mode[j] == 0):
            mode[j] = LOCKED
            locked = True
            r = _dot_row(el_vel, j, x)
            scale = r / _dot_rows(el_vel, j, el_inj, j)
            for i in range(x.shape[0]):
                x[i] -= el_inj[j, i] * scale
    if locked:
        stats[0] += 1


@_inline
def _unlock(mode):
    for j in range(mode.shape[0]):
        if mode[j] == LOCKED:
            mode[j] = 0


@_inline
def _apply(phib, gamb, gmcb, m, level, x, w, out):
    """out = Phi x + Gamma w + gamma for mode m over 2^level time units (exact ZOH)."""
    n = x.shape[0]
    for i in range(n):
        total = gmcb[m, level, i]
        for q in range(n):
            total += phib[m, level, i, q] * x[q]
        for q in range(w.shape[0]):
            total += gamb[m, level, i, q] * w[q]
        out[i] = total


@_inline
def hold_check(x, w, m, mode, el_kind, el_par, holdb):
    """True when every stuck Coulomb contact holds; its holding force is the precomputed affine
    row of mode m, phi_req = -L @ [x, w, 1] (O(n) instead of a right-hand side)."""
    n = x.shape[0]
    n_w = w.shape[0]
    for j in range(el_kind.shape[0]):
        if el_kind[j] == COULOMB and mode[j] == 0:
            total = holdb[m, j, n + n_w]
            for i in range(n):
                total += holdb[m, j, i] * x[i]
            for i in range(n_w):
                total += holdb[m, j, n + i] * w[i]
            if abs(total) > el_par[j, 1] * HOLD_MARGIN:
                return False
    return True


@_inline
def _consistent(x, w, m, mode, el_kind, el_par, el_i, el_v, el_n, holdb):
    """The one consistency test of the exact path (the main loop uses the same two functions, so
    a state is never judged differently by two code paths)."""
    check = quick_check_sparse(x, mode, el_kind, el_par, el_i, el_v, el_n)
    if check == 2:
        return hold_check(x, w, m, mode, el_kind, el_par, holdb)
    return check == 0


@_jit
def advance_exact(x, w, mode, levels, a, b, el_kind, el_pos, el_vel, el_inj, el_par, el_i, el_v, el_n, radix,
                  phib, gamb, gmcb, holdb, stats):
    """One sample of exact zero-order-hold propagation with events.

    The sample is 2^levels time units; ``phib[m, i]`` propagates mode m over 2^i units. An event
    is located by bisection on the exact solution (descending powers of two), the mode switched
    just after it, and the rest of the sample propagated exactly in the new mode -- no
    integration error, event times to h / 2^levels. Returns the number of events, -1 if the
    modes chatter (more than 1000 events in the sample)."""
    n = x.shape[0]
    n_el = el_kind.shape[0]
    lo = np.empty(n)
    cand = np.empty(n)
    f = np.empty(n)
    phireq = np.empty(max(n_el, 1))
    mask = np.zeros(max(n_el, 1), dtype=np.int64)
    remaining = np.int64(1) << levels
    events = 0
    while remaining > 0:
        m = 0
        for j in range(n_el):
            m += (0 if mode[j] == LOCKED else mode[j]) * radix[j]
        # the whole remaining span in the current mode, if no guard objects (the caller has
        # already found the whole sample inconsistent, so the first pass goes straight to bisection)
        if events > 0:
            for i in range(n):
                lo[i] = x[i]
            for level in range(levels, -1, -1):
                if remaining & (np.int64(1) << level):
                    _apply(phib, gamb, gmcb, m, level, lo, w, cand)
                    for i in range(n):
                        lo[i] = cand[i]
            if _consistent(lo, w, m, mode, el_kind, el_par, el_i, el_v, el_n, holdb):
                for i in range(n):
                    x[i] = lo[i]
                _unlock(mode)
                return events
        # bisection: the largest number of units after which every guard still holds
        for i in range(n):
            lo[i] = x[i]
        done = np.int64(0)
        for level in range(levels, -1, -1):
            step = np.int64(1) << level
            if done + step < remaining:
                _apply(phib, gamb, gmcb, m, level, lo, w, cand)
                if _consistent(cand, w, m, mode, el_kind, el_par, el_i, el_v, el_n, holdb):
                    for i in range(n):
                        lo[i] = cand[i]
                    done += step
        # one unit more crosses the guard: switch there
        _apply(phib, gamb, gmcb, m, 0, lo, w, cand)
        for i in range(n):
            x[i] = cand[i]
        remaining -= done + 1
        events = _take_event(x, w, mode, events, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask, stats)
        if events < 0:
            return -1
    _unlock(mode)
    return events


@_inline
def _mode_index(mode, radix):
    m = 0
    for j in range(mode.shape[0]):
        m += (0 if mode[j] == LOCKED else mode[j]) * radix[j]
    return m


@_jit
def _break_away(xw, n, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, known):
    """The inputs jumped at a sample instant and a stuck contact may not hold them: switch now.
    ``known``: the caller's guard rows already found it cannot; the modes are settled then even
    if the right-hand side, rounded differently, puts the holding force exactly at the limit."""
    x = xw[:n]
    w = xw[n: n + b.shape[1]]  # xw is padded with zeros beyond the inputs
    n_el = el_kind.shape[0]
    f = np.empty(n)
    phireq = np.empty(max(n_el, 1))
    mask = np.zeros(max(n_el, 1), dtype=np.int64)
    if violated(x, w, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq, mask) or known:
        switch_modes(x, w, mode, mask, a, b, el_kind, el_pos, el_vel, el_inj, el_par, f, phireq)
        return 1
    return 0


# what ended a stretch of fast ticks (see _ticks)
TICKS_DONE, TICKS_BREAK_AWAY, TICKS_EVENT, TICKS_NOT_FINITE = 0, 1, 2, 3


@_jit
def run_loop(k_start, k_stop, xw, xn, mode, cs, dbuf, ip, fp, rows_i, rows_v, rows_n, ref, dist, cmd_off,
             a, b, el_kind, el_pos, el_vel, el_inj, el_par, el_i, el_v, el_n, radix, phib, gamb, gmcb, holdb,
             step_t, step_c, g_count, g_hold, g_sign, g_thr, g_c0, g_i, g_v, g_n,
             xw_rec, m_rec, c_rec, stats):
    """Advance the closed loop over ticks k_start .. k_stop-1 (controller, record, plant), recording
    every ``ip[I_REC_EVERY]`` ticks; tick ``ip[I_N_TOTAL]`` (the end) is recorded, not propagated.

    ``xw = [x, w, 0..]``: the plant state followed by the inputs held over the sample (and zeros
    up to ``padded_width(n + n_w)`` entries), so that one table ``step_t[m]`` (``[Phi_m, Gamma_m]``
    transposed, zero rows and columns for the padding) propagates both and the guard rows of
    mode m read both; ``xw_rec`` records its first n + n_w entries. ``xn`` (as long as ``xw``)
    receives the state at the end of a sample before it is accepted. The caller places ``xw``,
    ``xn``, ``cs`` and ``dbuf`` on cache lines of their own (:func:`working_arrays`). The ticks
    themselves run in :func:`_ticks`, which contains no calls; it stops for the rare work (mode
    events, a contact breaking away) done here.
    A run from tick 0 first sets ``mode`` to the modes consistent with the initial state.
    Returns (events, status, tick); status 0 ok, 1 chattering, 2 not finite (at ``tick``)."""
    n = a.shape[0]
    n_w = b.shape[1]
    use_zoh = ip[I_USE_ZOH]
    events = 0
    k = k_start
    resume = 0
    if k_start == 0:  # the modes consistent with the initial state, before any command is applied
        initial_modes_of(xw[:n], xw[n: n + n_w], mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par)
    while k < k_stop:
        m = _mode_index(mode, radix) if use_zoh == 1 else 0
        why, k = _ticks(k, k_stop, resume, m, n, n_w, xw, xn, mode, cs, dbuf, ip, fp, rows_i, rows_v, rows_n, ref, dist,
                        cmd_off, el_kind, step_t, step_c, g_count, g_hold, g_sign, g_thr, g_c0, g_i, g_v, g_n,
                        xw_rec, m_rec, c_rec)
        resume = 0
        if why == TICKS_DONE:
            break
        if why == TICKS_NOT_FINITE:
            return events, 2, k
        if why == TICKS_BREAK_AWAY:  # tick k stopped after its controller: settle the modes, then go on
            events += _break_away(xw, n, mode, a, b, el_kind, el_pos, el_vel, el_inj, el_par, use_zoh == 1)
            resume = 1
            continue
        # TICKS_EVENT: tick k is recorded; its sample crosses a guard (or is always integrated)
        x = xw[:n]
        w = xw[n: n + n_w]
        if use_zoh == 1 and ip[I_EXACT_EVENTS] == 1:
            stats[1] += 1
            count = advance_exact(x, w, mode, ip[I_LEVELS], a, b, el_kind, el_pos, el_vel, el_inj, el_par, el_i, el_v,
                                  el_n, radix, phib, gamb, gmcb, holdb, stats)
        else:
            count = advance_rk4(x, w, mode, fp[F_H], ip[I_NSUB], a, b, el_kind, el_pos, el_vel, el_inj, el_par, stats)
        if count < 0:
            return events, 1, k
        events += count
        total = 0.0
        for i in range(n):
            total += x[i]
        if not math.isfinite(total):
            return events, 2, k
        k += 1
    return events, 0, k_stop


@_jit
def _ticks(k_start, k_stop, resume, m, n, n_w, xw, xn, mode, cs, dbuf, ip, fp, rows_i, rows_v, rows_n, ref, dist,
           cmd_off, el_kind, step_t, step_c, g_count, g_hold, g_sign, g_thr, g_c0, g_i, g_v, g_n, xw_rec, m_rec, c_rec):
    """Ticks k_start .. k_stop-1 while nothing happens: (why it stopped, at which tick).

    No calls in here, not even to helpers that are never reached: numba keeps every array of a
    possible call alive around it, and a single such call site measured +18 ns a tick. With
    ``resume`` the first tick skips its controller (already done before a break-away)."""
    n_q = n + n_w
    n_pad = xw.shape[0]  # padded_width(n_q); step_t[m] has zero rows there
    # n rounded up to a multiple of 4; step_t and step_c have zero columns there. The product
    # runs over whole vectors of 4 rows, no scalar remainder (91.7 -> 87.5 ns a tick, 5M4S axis)
    n_rows = step_t.shape[2]
    off_step = 1 if cmd_off.shape[0] > 1 else 0  # no command offset: one zero, not a zero per tick
    n_el = el_kind.shape[0]
    delay = ip[I_DELAY]
    rec_every = ip[I_REC_EVERY]
    # tick counters instead of k % n per tick (integer divisions)
    n_pos = ip[I_N_POS]
    n_spd = ip[I_N_SPD]
    n_cur = ip[I_N_CUR]
    slots = delay + 1
    phase_pos = k_start % n_pos
    phase_spd = k_start % n_spd
    phase_cur = k_start % n_cur
    phase_rec = k_start % rec_every
    r_i = (k_start + rec_every - 1) // rec_every  # records so far: ticks 0, R, 2R, .. before k_start
    slot = k_start % slots
    control = ip[I_CONTROL]
    has_pos = ip[I_HAS_POS]
    has_cur = ip[I_HAS_CUR]
    n_total = ip[I_N_TOTAL]
    use_zoh = ip[I_USE_ZOH]
    limit_kind = ip[I_LIMIT_KIND]
    speed_mode = ip[I_SPEED_MODE]
    structure = ip[I_STRUCT]
    anti_windup = ip[I_AW]
    cmd_max = fp[F_CMD_MAX]
    # back-EMF limit: one multiplication instead of two divisions a tick (the limit then differs from
    # speed_dependent_limits by an ulp at most)
    inv_r = 1.0 / fp[F_R] if fp[F_R] > 0.0 else 0.0
    resolution = fp[F_RES]
    inv_res = 1.0 / resolution if resolution > 0.0 else 0.0
    kv = fp[F_KV]
    kffv = fp[F_KFFV]
    kffa = fp[F_KFFA]
    vmax = fp[F_VMAX]
    kp = fp[F_KP]
    ki_step = fp[F_KI_STEP]
    per_t_spd = 1.0 / fp[F_T_SPD] if fp[F_T_SPD] > 0.0 else 0.0
    for k in range(k_start, k_stop):
        if resume == 1 and k == k_start:
            applied = xw[n]
            slot += 1
            if slot == slots:
                slot = 0
        else:
            # ---- limits of the command (static, or the back-EMF limit of a synchronous motor)
            hi = cmd_max
            lo = -hi
            if limit_kind == 2:
                omega = 0.0
                for p in range(rows_n[3]):
                    omega += rows_v[3, p] * xw[rows_i[3, p]]
                if inv_r > 0.0:
                    hi = min(cmd_max, max(0.0, (fp[F_U] - fp[F_KE] * omega) * inv_r))
                    lo = -min(cmd_max, max(0.0, (fp[F_U] + fp[F_KE] * omega) * inv_r))
            # ---- controller
            if control == 1:
                if has_pos == 1 and phase_pos == 0:
                    y = 0.0
                    for p in range(rows_n[0]):
                        y += rows_v[0, p] * xw[rows_i[0, p]]
                    if resolution > 0.0:
                        y = math.floor(y * inv_res + 0.5) * resolution
                    cs[S_YPOS] = y
                    vset = kv * (ref[k, 0] - y) + kffv * ref[k, 1]
                    if vset > vmax:
                        vset = vmax
                    elif vset < -vmax:
                        vset = -vmax
                    cs[S_VSET] = vset
                if phase_spd == 0:
                    reading = 0.0  # the speed, or the position it is derived from
                    for p in range(rows_n[1]):
                        reading += rows_v[1, p] * xw[rows_i[1, p]]
                    if speed_mode == 0:
                        vm = reading
                    else:
                        yq = reading
                        if resolution > 0.0:
                            yq = math.floor(yq * inv_res + 0.5) * resolution
                        if speed_mode == 1:
                            vm = (yq - cs[S_Y1]) * per_t_spd
                        else:
                            vm = (yq - cs[S_Y2]) * (0.5 * per_t_spd)
                        cs[S_Y2] = cs[S_Y1]
                        cs[S_Y1] = yq
                    cs[S_VMEAS] = vm
                    vset = cs[S_VSET] if has_pos == 1 else ref[k, 0]
                    e = vset - vm
                    cs[S_VERR] = e
                    if structure == 0:
                        u = kp * e
                    elif structure == 1:
                        u = kp * e + cs[S_I]
                    else:
                        u = cs[S_I] - kp * vm
                    if has_pos == 1:
                        u += kffa * ref[k, 2]
                    if has_cur == 1:
                        limit_hi = fp[F_IMAX]
                        limit_lo = -fp[F_IMAX]
                        cs[S_ISET] = min(max(u, limit_lo), limit_hi)
                    else:
                        u += cmd_off[k * off_step]
                        limit_hi = hi
                        limit_lo = lo
                        cs[S_CMD_RAW] = u
                        cs[S_CMD] = min(max(u, lo), hi)
                    if structure != 0:
                        windup = anti_windup == 1 and ((u > limit_hi and e > 0.0) or (u < limit_lo and e < 0.0))
                        if not windup:
                            cs[S_I] += ki_step * e
                if has_cur == 1 and phase_cur == 0:
                    im = 0.0
                    for p in range(rows_n[2]):
                        im += rows_v[2, p] * xw[rows_i[2, p]]
                    ei = cs[S_ISET] - im
                    uv = fp[F_KPC] * ei + cs[S_IC] + cmd_off[k * off_step]
                    cs[S_CMD_RAW] = uv
                    cs[S_CMD] = min(max(uv, lo), hi)
                    windup = (uv > hi and ei > 0.0) or (uv < lo and ei < 0.0)
                    if not windup:
                        cs[S_IC] += fp[F_KIC_STEP] * ei
            else:
                u = ref[k, 0] + cmd_off[k * off_step]
                cs[S_CMD_RAW] = u
                cs[S_CMD] = min(max(u, lo), hi)
            # ---- computation delay: the command computed now is applied `delay` ticks later
            dbuf[slot] = cs[S_CMD]
            slot += 1
            if slot == slots:
                slot = 0
            applied = dbuf[slot]  # written `delay` ticks ago: slot (k + 1) mod (delay + 1) = (k - delay) mod (delay + 1)
            xw[n] = applied
            for i in range(1, n_w):
                xw[n + i] = dist[k, i - 1]
            # the inputs jump at the sample instant: a stuck contact that cannot hold the new
            # inputs breaks away now, not one bisection unit later
            if use_zoh == 1:
                for g in range(g_hold[m]):
                    s = g_c0[m, g]
                    for p in range(g_n[m, g]):
                        s += g_v[m, g, p] * xw[g_i[m, g, p]]
                    if abs(s) > g_thr[m, g]:  # holding rows are |force| <= limit rows (sign 0)
                        return TICKS_BREAK_AWAY, k
            else:
                for j in range(n_el):
                    if el_kind[j] == COULOMB and mode[j] == 0:
                        return TICKS_BREAK_AWAY, k
        # ---- record the state at t_k with what is applied over [t_k, t_k+1)
        if phase_rec == 0:
            for i in range(n_q):  # one row [x, w]: one copy loop instead of two (-3 ns a tick)
                xw_rec[r_i, i] = xw[i]
            for j in range(n_el):
                m_rec[r_i, j] = mode[j]
            c_rec[r_i, 0] = cs[S_YPOS]
            c_rec[r_i, 1] = cs[S_VSET]
            c_rec[r_i, 2] = cs[S_VMEAS]
            c_rec[r_i, 3] = cs[S_I]
            c_rec[r_i, 4] = cs[S_CMD_RAW]
            c_rec[r_i, 5] = cs[S_ISET]
            r_i += 1
        if k == n_total:
            return TICKS_DONE, k
        phase_pos += 1
        if phase_pos == n_pos:
            phase_pos = 0
        phase_spd += 1
        if phase_spd == n_spd:
            phase_spd = 0
        phase_cur += 1
        if phase_cur == n_cur:
            phase_cur = 0
        phase_rec += 1
        if phase_rec == rec_every:
            phase_rec = 0
        if use_zoh == 0:
            return TICKS_EVENT, k  # RK4 every sample, in run_loop
        # ---- plant over one sample: xn = [Phi Gamma] [x; w] + gamma, xw padded with zeros to 4, 8
        # or 12 columns, or a multiple of 16 (padded_width). Up to 12 columns each xn[i] is one
        # balanced sum of all its columns (no partial sums stored and reloaded: measured 100 -> 91 ns
        # a tick on the 5M4S axis, n = 11, 12 columns); wider plants sum blocks of 16 that way.
        # (A general loop over passes of 4 as the last branch made the whole tick 10 ns slower.)
        if n_pad == 12:
            x0 = xw[0]
            x1 = xw[1]
            x2 = xw[2]
            x3 = xw[3]
            x4 = xw[4]
            x5 = xw[5]
            x6 = xw[6]
            x7 = xw[7]
            x8 = xw[8]
            x9 = xw[9]
            x10 = xw[10]
            x11 = xw[11]
            for i in range(n_rows):
                s0 = (step_t[m, 0, i] * x0 + step_t[m, 1, i] * x1) + (step_t[m, 2, i] * x2 + step_t[m, 3, i] * x3)
                s1 = (step_t[m, 4, i] * x4 + step_t[m, 5, i] * x5) + (step_t[m, 6, i] * x6 + step_t[m, 7, i] * x7)
                s2 = (step_t[m, 8, i] * x8 + step_t[m, 9, i] * x9) + (step_t[m, 10, i] * x10 + step_t[m, 11, i] * x11)
                xn[i] = step_c[m, i] + ((s0 + s1) + s2)
        elif n_pad == 8:
            x0 = xw[0]
            x1 = xw[1]
            x2 = xw[2]
            x3 = xw[3]
            x4 = xw[4]
            x5 = xw[5]
            x6 = xw[6]
            x7 = xw[7]
            for i in range(n_rows):
                s0 = (step_t[m, 0, i] * x0 + step_t[m, 1, i] * x1) + (step_t[m, 2, i] * x2 + step_t[m, 3, i] * x3)
                s1 = (step_t[m, 4, i] * x4 + step_t[m, 5, i] * x5) + (step_t[m, 6, i] * x6 + step_t[m, 7, i] * x7)
                xn[i] = step_c[m, i] + (s0 + s1)
        elif n_pad == 4:
            x0 = xw[0]
            x1 = xw[1]
            x2 = xw[2]
            x3 = xw[3]
            for i in range(n_rows):
                s0 = (step_t[m, 0, i] * x0 + step_t[m, 1, i] * x1) + (step_t[m, 2, i] * x2 + step_t[m, 3, i] * x3)
                xn[i] = step_c[m, i] + s0
        else:  # n_pad a multiple of 16: blocks of 16 columns
            for i in range(n_rows):
                xn[i] = step_c[m, i]
            for block in range(0, n_pad, 16):
                x0 = xw[block + 0]
                x1 = xw[block + 1]
                x2 = xw[block + 2]
                x3 = xw[block + 3]
                x4 = xw[block + 4]
                x5 = xw[block + 5]
                x6 = xw[block + 6]
                x7 = xw[block + 7]
                x8 = xw[block + 8]
                x9 = xw[block + 9]
                x10 = xw[block + 10]
                x11 = xw[block + 11]
                x12 = xw[block + 12]
                x13 = xw[block + 13]
                x14 = xw[block + 14]
                x15 = xw[block + 15]
                for i in range(n_rows):
                    s0 = (step_t[m, block + 0, i] * x0 + step_t[m, block + 1, i] * x1) + (step_t[m, block + 2, i] * x2 + step_t[m, block + 3, i] * x3)
                    s1 = (step_t[m, block + 4, i] * x4 + step_t[m, block + 5, i] * x5) + (step_t[m, block + 6, i] * x6 + step_t[m, block + 7, i] * x7)
                    s2 = (step_t[m, block + 8, i] * x8 + step_t[m, block + 9, i] * x9) + (step_t[m, block + 10, i] * x10 + step_t[m, block + 11, i] * x11)
                    s3 = (step_t[m, block + 12, i] * x12 + step_t[m, block + 13, i] * x13) + (step_t[m, block + 14, i] * x14 + step_t[m, block + 15, i] * x15)
                    xn[i] += (s0 + s1) + (s2 + s3)
        for i in range(n, n_q):
            xn[i] = xw[i]
        # guard rows of the mode (written out: see the docstring)
        for g in range(g_count[m]):
            s = g_c0[m, g]
            for p in range(g_n[m, g]):
                s += g_v[m, g, p] * xn[g_i[m, g, p]]
            sign = g_sign[m, g]
            if sign > 0:
                value = s
            elif sign < 0:
                value = -s
            else:
                value = abs(s)
            if value > g_thr[m, g]:
                return TICKS_EVENT, k
        total = 0.0
        for i in range(n):
            xw[i] = xn[i]
            total += xn[i]
        if not math.isfinite(total):  # a NaN or inf anywhere makes the sum non-finite
            return TICKS_NOT_FINITE, k
    return TICKS_DONE, k_stop


def working_arrays(n_pad: int, delay: int):
    """(xw, xn, cs, dbuf) of the loop, each starting on a 64-byte cache line of one block.

    Where malloc happened to put these small, per-tick written arrays relative to each other
    changed the 5M4S loop from 84 to 99 ns a tick (xw and xn sharing a cache line, loads and
    stores aliasing, or vectors split across lines); placed like this it is the same in every run."""
    span, cs_span = (n_pad + 7) // 8 * 8, (N_STATE + 7) // 8 * 8  # doubles, whole cache lines
    block = np.zeros(2 * span + cs_span + delay + 1 + 8)
    a = (-block.ctypes.data) % 64 // 8
    b, c, d = a + span, a + 2 * span, a + 2 * span + cs_span
    return block[a: a + n_pad], block[b: b + n_pad], block[c: c + N_STATE], block[d: d + delay + 1]


_LOADED: set[str] = set()  # the paths of ensure_loaded done in this process


def ensure_loaded(path: str = "sampled") -> float:
    """Load (or, the first time on a machine, compile) the compiled functions a simulation path
    needs ("sampled": the loop and the table builders; "variable": the plant's derivative);
    seconds spent.

    Called before a simulation's clock starts, so ``wall_time_s`` measures simulation work and
    the one-time cost of numba's cache is reported apart (~0.5 s per process, most of it numba
    setting itself up; each function then ~5-40 ms, so a path loads only what it calls).
    """
    if path in _LOADED or not HAVE_NUMBA:
        return 0.0
    import time

    start = time.perf_counter()
    n, n_w, n_el = 2, 1, 1
    x = np.zeros(n)
    w = np.zeros(n_w)
    mode = np.ones(n_el, dtype=np.int64)
    mask = np.zeros(n_el, dtype=np.int64)
    a = np.zeros((n, n))
    b = np.zeros((n, n_w))
    kind = np.zeros(n_el, dtype=np.int64)
    vec = np.zeros((n_el, n))
    par = np.zeros((n_el, 4))
    f = np.zeros(n)
    phireq = np.zeros(n_el)
    if path == "variable":  # the sampled path calls these only from inside run_loop
        switch_modes(x, w, mode, mask, a, b, kind, vec, vec, vec, par, f, phireq)
        rhs(x, w, mode, a, b, kind, vec, vec, vec, par, f, phireq)
        none = np.zeros((0, n))  # no elements: the same types, nothing to divide by
        initial_modes_of(x, w, mode[:0], a, b, kind[:0], none, none, none, par[:0])
        _LOADED.add(path)
        return time.perf_counter() - start
    ip = np.zeros(N_INT_PARAMS, dtype=np.int64)
    ip[I_N_POS] = ip[I_N_SPD] = ip[I_N_CUR] = ip[I_REC_EVERY] = ip[I_NSUB] = 1
    ip[I_USE_ZOH] = 1
    fp = np.zeros(N_FLOAT_PARAMS)
    fp[F_H] = 1.0
    fp[F_CMD_MAX] = fp[F_VMAX] = fp[F_IMAX] = np.inf
    z_i = np.zeros((4, n), dtype=np.int64)
    i1 = np.zeros(1, dtype=np.int64)
    i2 = np.zeros((1, 1), dtype=np.int64)
    n_pad = 4  # n + n_w rounded up to a multiple of 4
    run_loop(0, 1, np.zeros(n_pad), np.zeros(n_pad), np.zeros(0, dtype=np.int64), np.zeros(N_STATE), np.zeros(1), ip, fp, z_i, np.zeros((4, n)),
             np.zeros(4, dtype=np.int64), np.zeros((2, 3)), np.zeros((2, 0)), np.zeros(2), a, np.zeros((n, n_w)),
             np.zeros(0, dtype=np.int64), np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, 4)),
             np.zeros((0, n), dtype=np.int64), np.zeros((0, n)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64),
             np.zeros((1, 1, n, n)), np.zeros((1, 1, n, n_w)), np.zeros((1, 1, n)), np.zeros((1, 0, n + n_w + 1)),
             np.zeros((1, n_pad, n)), np.zeros((1, n)), i1, i1.copy(), i2, np.zeros((1, 1)), np.zeros((1, 1)),
             np.zeros((1, 1, 1), dtype=np.int64), np.zeros((1, 1, 1)), i2.copy(),
             np.zeros((2, n + n_w)), np.zeros((2, 0), dtype=np.int64), np.zeros((2, N_INTERNAL)),
             np.zeros(2, dtype=np.int64))
    # the table builders, called from Python inside the timed region
    from . import _tables

    _tables.warm_up()
    _LOADED.add(path)
    return time.perf_counter() - start
