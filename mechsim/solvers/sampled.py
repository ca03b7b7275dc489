"""The sampled-data solver: a piecewise-affine plant and a sampled (or no) controller, tick by tick.

Sets up the compiled loop of :mod:`._loop`, builds the exact zero-order-hold maps of each mode
the first time the loop enters it (:class:`ModeTableCache`, kept on the plant, so later runs with
the same sample period reuse them) and returns the records (:class:`SampledRun`).

The hold maps of mode m over ``tau`` are ``[Phi, Gamma, gamma] = expm([[A_m, B_m, e_m], [0, 0, 0]] tau)``
(:meth:`~mechsim.models.plant.Plant.affine`), for ``tau = h / 2^(L - l)``, l = 0 .. L: the event
location levels. Every fifth level (and the top, tau = h) is a direct ``scipy.linalg.expm``; the
levels between are squared up from the one below, at most four squarings (the error of squaring
grows with each; this keeps every level within 1e-12 of a direct exponential).
"""

from __future__ import annotations

import math
import time
import numpy as np

from ..errors import AnalysisError, ModelError
from . import _loop
from .records import Records

EVENT_LEVELS = 20  # events located to h / 2^20 (0.1 ns at 8 kHz)
ANCHOR_EVERY = 5  # a direct matrix exponential every 5 levels, squared up in between
OMEGA_H = 0.3  # RK4 sub-step from the fastest eigenvalue: |lambda| * h_sub <= 0.3
PROGRESS_CHUNK = 20000  # ticks per call of the loop when progress is reported


def decode_key(key: int, counts: np.ndarray) -> np.ndarray:
    """The element modes of a plant mode key (mixed radix, first element most significant)."""
    modes = np.zeros(len(counts), dtype=np.int64)
    for j in reversed(range(len(counts))):
        modes[j] = key % counts[j]
        key //= counts[j]
    return modes


class ModeTableCache:
    """Hold maps of the modes a plant has entered at one sample period, built on demand."""

    def __init__(self, plant, h: float, levels: int, capacity: int = 4):
        self.plant, self.h, self.levels = plant, h, levels
        n, n_w, count = plant.order, plant.b.shape[1], len(plant.elements)
        self.shape = (n, n_w, count)
        self._allocate(capacity)
        self.filled = 0
        self.seconds = 0.0  # spent building

    def _allocate(self, capacity: int) -> None:
        n, n_w, count = self.shape
        old = getattr(self, "arrays", None)
        arrays = _loop.ModeTables(np.full(capacity, -1, dtype=np.int64), np.zeros((capacity, self.levels + 1, n + n_w, n)),
                                  np.zeros((capacity, self.levels + 1, n)), np.zeros((capacity, count, n + n_w + 1)))
        if old is not None:
            for new_array, old_array in zip(arrays, old):
                new_array[: old_array.shape[0]] = old_array
        self.arrays = arrays

    def build(self, key: int) -> None:
        """Add the maps of the mode with this key."""
        import scipy.linalg

        start = time.perf_counter()
        if self.filled == self.arrays.keys.shape[0]:
            self._allocate(2 * self.filled)
        plant = self.plant
        modes = decode_key(int(key), plant.element_tables.count)
        a, b, e = plant.affine(modes)
        if not np.all(np.isfinite(e)):
            raise ModelError(f"mode {modes.tolist()} rests on an end stop that is not there")
        n, n_w, _ = self.shape
        aug = np.zeros((n + n_w + 1, n + n_w + 1))
        aug[:n, :n], aug[:n, n: n + n_w], aug[:n, -1] = a, b, e
        slot = self.filled
        top = self.levels
        maps = [None] * (top + 1)
        for level in range(top, -1, -1):
            if (top - level) % ANCHOR_EVERY == 0 or level == 0:
                maps[level] = scipy.linalg.expm(aug * (self.h / 2.0 ** (top - level)))
        for level in range(top + 1):
            if maps[level] is None:
                maps[level] = maps[level - 1] @ maps[level - 1]
        for level, big in enumerate(maps):
            self.arrays.maps[slot, level] = big[:n, : n + n_w].T
            self.arrays.affine[slot, level] = big[:n, -1]
        self.arrays.hold[slot] = plant.holding_rows(modes)
        self.arrays.keys[slot] = key
        self.filled += 1
        self.seconds += time.perf_counter() - start


def fastest_rate(plant) -> float:
    """Largest |eigenvalue| over the stiffest modes (each element in its stiffest mode)."""
    modes = []
    for element in plant.elements:
        stiffness = [(abs(a.position) + abs(a.rate)) if a is not None else -1.0
                     for a in (element.affine(m) for m in element.Mode)] if element.piecewise_linear else [0.0]
        modes.append(int(np.argmax(stiffness)))
    a, _, _ = plant.affine(np.array(modes, dtype=np.int64))
    rate = float(np.max(np.abs(np.linalg.eigvals(a)))) if a.size else 0.0
    return max(rate, 1e-12)  # a plant without dynamics still gets a positive rate (2 sub-steps)


def ensure_loaded() -> float:
    """Load (or, the first time on a machine, compile) the compiled loop; seconds spent. Called
    before a simulation's clock starts, so ``wall_time_s`` measures simulation work."""
    return _loop_warm_up()


_LOADED = []


def _loop_warm_up() -> float:
    if _LOADED or not _loop.HAVE_NUMBA:
        return 0.0
    start = time.perf_counter()
    from ..control.cascade import STATE, PARAMETERS
    from ..control.limits import LIMITS
    from ..models.elements import CoulombFriction, element_tables

    n = 2
    element = CoulombFriction("warm", np.array([0.0, 0.0]), np.array([0.0, 1.0]), np.array([0.0, 1.0]), "N", sliding=1.0, static=1.0)
    for elements in ((element,), ()):
        el = element_tables(elements, n)
        params = np.zeros(1, PARAMETERS).view(np.recarray)
        params[0].position_ticks = params[0].speed_ticks = params[0].current_ticks = 1
        limits = np.zeros(1, LIMITS).view(np.recarray)
        limits[0].max_command = np.inf
        control = _loop.Control(params, np.zeros(1, STATE).view(np.recarray), np.zeros(0), limits, np.zeros((3, n)), np.zeros(n))
        signals = _loop.Signals(np.zeros((2, 3)), np.zeros((2, 0)), np.zeros(2))
        for exact in (1, 0):
            tables = _loop.ModeTables(np.zeros(1, dtype=np.int64), np.zeros((1, 1, n + 1, n)), np.zeros((1, 1, n)),
                                      np.zeros((1, len(elements), n + 2)))
            work = _loop.Work(np.zeros(n + 1), np.zeros(n), np.zeros(len(elements), dtype=np.int64),
                              np.zeros(len(elements), dtype=np.int64), np.zeros(_loop.STATUS_SIZE, dtype=np.int64),
                              np.zeros(max(len(elements), 1)), np.zeros(max(len(elements), 1), dtype=np.int64))
            records = _loop.RecordArrays(np.zeros((2, n + 1)), np.zeros((2, len(elements)), dtype=np.int64), np.zeros((2, 6)))
            settings = _loop.Settings(1.0, 1, 1, 0, exact, 1, 1)
            _loop.run_loop(0, 2, settings, _loop.PlantArrays(np.zeros((n, n)), np.zeros((n, 1))), el, tables, control,
                           signals, work, records)
    _LOADED.append(True)
    return time.perf_counter() - start


def run_sampled(plant, controller, *, h: float, n_total: int, reference: np.ndarray, disturbance: np.ndarray,
                offset: np.ndarray, x0: np.ndarray, method: str = "auto", substeps: int | None = None, record_every: int = 1,
                name: str = "run", progress=None) -> Records:
    """Run the loop over ticks 0 .. n_total (the last recorded, not propagated).

    ``reference`` (n_total + 1, 3), ``disturbance`` (n_total + 1, n_d), ``offset`` (n_total + 1,)
    on the ticks; ``method``: ``auto`` (exact for piecewise-linear plants, else RK4), ``zoh`` or
    ``rk4``; ``progress(fraction)`` is called between chunks of a long run.
    """
    from ..control.cascade import INTERNALS
    from ..control.limits import limits_record

    pwl = plant.piecewise_linear
    if method == "zoh" and not pwl:
        raise AnalysisError("method 'zoh' needs a piecewise-linear plant; this one has smooth non-linear elements (use rk4 or auto)")
    exact = method in ("auto", "zoh") and pwl
    n, n_w, count = plant.order, plant.b.shape[1], len(plant.elements)
    if substeps:
        nsub = substeps
    elif exact:
        nsub = 1  # not used: the exact path never sub-steps
    else:
        nsub = max(2, int(math.ceil(h * fastest_rate(plant) / OMEGA_H)))
    levels = EVENT_LEVELS if (exact and count) else 0
    cache = None
    if exact:
        caches = plant.mode_table_caches  # one per sample period and level count
        cache = caches.get((h, levels))
        if cache is None:
            cache = caches[(h, levels)] = ModeTableCache(plant, h, levels)
    built_before, seconds_before = (cache.filled, cache.seconds) if cache else (0, 0.0)
    el = plant.element_tables
    if controller is not None:
        params, state = controller.parameters(), controller.initial_state(x0)
        rows, delay_line = controller.rows, np.zeros(controller.delay)
    else:
        from ..control.cascade import PARAMETERS, STATE

        params, state = np.zeros(1, PARAMETERS).view(np.recarray), np.zeros(1, STATE).view(np.recarray)
        rows, delay_line = np.zeros((3, n)), np.zeros(0)
    control = _loop.Control(params, state, delay_line, limits_record(plant.actuator), np.ascontiguousarray(rows, dtype=float),
                            np.ascontiguousarray(plant.speed_row, dtype=float))
    signals = _loop.Signals(np.ascontiguousarray(reference, dtype=float), np.ascontiguousarray(disturbance, dtype=float),
                            np.ascontiguousarray(offset, dtype=float))
    xw = np.zeros(n + n_w)
    xw[:n] = x0
    # the modes consistent with the initial state, before any command is applied
    mode = plant.initial_modes(x0, np.zeros(n_w))
    work = _loop.Work(xw, np.zeros(n), np.ascontiguousarray(mode, dtype=np.int64), np.zeros(count, dtype=np.int64),
                      np.zeros(_loop.STATUS_SIZE, dtype=np.int64), np.zeros(max(count, 1)), np.zeros(max(count, 1), dtype=np.int64))
    n_rec = n_total // record_every + 1
    records = _loop.RecordArrays(np.empty((n_rec, n + n_w)), np.zeros((n_rec, count), dtype=np.int64), np.zeros((n_rec, len(INTERNALS))))
    settings = _loop.Settings(float(h), int(n_total), int(record_every), int(levels), 1 if exact else 0, int(nsub),
                              1 if controller is not None else 0)
    plant_arrays = _loop.PlantArrays(np.ascontiguousarray(plant.a, dtype=float), np.ascontiguousarray(plant.b, dtype=float))
    empty = _loop.ModeTables(np.full(1, -1, dtype=np.int64), np.zeros((1, 1, n + n_w, n)), np.zeros((1, 1, n)),
                             np.zeros((1, count, n + n_w + 1)))
    events = 0
    tick = 0
    chunk = PROGRESS_CHUNK if (progress is not None and n_total > PROGRESS_CHUNK) else n_total + 1
    loop_start = time.perf_counter()
    while tick <= n_total:
        stop = min(tick + chunk, n_total + 1)
        status, tick, found = _loop.run_loop(tick, stop, settings, plant_arrays, el, cache.arrays if cache else empty,
                                             control, signals, work, records)
        events += found
        if status == _loop.NEED_TABLES:
            cache.build(int(work.status[_loop.W_NEEDED]))
            continue
        if status == _loop.CHATTER:
            raise AnalysisError(f"{name}: more than {_loop.MAX_EVENTS} mode events within one sample at t = {tick * h:.6g} s "
                                "(chattering); check friction and contact parameters")
        if status == _loop.NOT_FINITE:
            raise AnalysisError(f"{name}: the state became infinite or NaN at t = {tick * h:.6g} s (unstable loop?)")
        if progress is not None and chunk <= n_total:
            elapsed = time.perf_counter() - loop_start
            fraction = min(1.0, tick / (n_total + 1))
            if elapsed / max(fraction, 1e-9) > 2.0:  # only runs expected to take more than ~2 s
                progress(fraction)
    table_seconds = cache.seconds - seconds_before if cache else 0.0
    integration_seconds = time.perf_counter() - loop_start - table_seconds
    if exact:
        method_name = "exact zero-order hold (matrix exponential per mode)"
        if count:
            method_name += f", events located on the exact solution to h/2^{levels}"
    else:
        method_name = f"RK4, {nsub} sub-steps per sample, event location by bisection"
    notes = []
    chattered = int(work.status[_loop.W_CHATTERED])
    if chattered:
        notes.append(f"in {chattered} sample(s) a friction contact chattered at its breakaway force (stiff parts "
                     "vibrating while the force hovers at the limit); it was held stuck at the limit for the rest of "
                     "those samples")
    x_rec, w_rec = records.xw[:, :n], records.xw[:, n:]
    # the hold maps built during the run count as setup (wall time), not as integration
    return Records(time=np.arange(0, n_total + 1, record_every) * h, x=x_rec, w=w_rec, modes=records.modes,
                   internals=records.internals, reference=signals.reference[::record_every], steps=n_total, events=events,
                   method=method_name, substeps=None if exact else nsub, notes=tuple(notes),
                   integration_seconds=integration_seconds, modes_built=cache.filled - built_before if cache else 0)
