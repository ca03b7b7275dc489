r"""Hunting stability of a rail vehicle: eigenvalues vs speed, linear and non-linear critical speed.

Linear: the vehicle with the linear contact (an equivalent cone,
:class:`~mechsim.rail.vehicle.ConicalContact`) and Kalker's linear creep is linearised about
straight-track centring at each speed; the least-damped eigenvalue ``s = sigma + j omega`` (largest
real part) is followed over the speeds. The **linear critical speed** is the lowest speed where
its real part crosses zero, located by Brent's method between the scanned speeds that bracket the
sign change; the **hunting frequency** is ``omega / 2 pi`` there. Damping ratio
``zeta = -sigma / |s|``.

Non-linear (by simulation with the vehicle's own contact and creep law): at each speed the
leading wheelset is displaced laterally and released; the run is **unstable** when the largest
oscillation amplitude (half peak-to-peak) of any wheelset's lateral displacement in the last
``window`` seconds is at least ``growth`` times that in the first window after release (a growing
or sustained oscillation) and above 10 um, **stable** otherwise. A run in which a wheel's normal
force goes below zero (flange climbing, lift-off: outside the rigid-contact model) is flagged. Bisection between a stable and an unstable speed gives the **non-linear
critical speed** (for the chosen disturbance: a larger one finds a lower speed on a subcritical
branch) to ``tolerance``. The **bifurcation diagram** (limit-cycle amplitude vs speed) comes from
a continuation from the highest speed down, each speed starting from the state the previous one
ended in (:func:`bifurcation_diagram`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import brentq

from .vehicle import RailVehicle

__all__ = ["LinearStability", "NonlinearStability", "CriticalSpeedResult", "linear_stability",
           "nonlinear_critical_speed", "simulate_vehicle"]


@dataclass(frozen=True)
class LinearStability:
    """Eigenvalues of the linearised vehicle over speed.

    ``speeds`` (m/s); ``eigenvalues`` (n_speeds, n_states) complex (1/s), each row sorted by
    descending real part; ``least_damped`` the first column; ``critical_speed`` (m/s, None if
    the real part stays negative over the range) with ``hunting_frequency`` (Hz) and
    ``critical_eigenvalue``; ``conicity`` of the linear contact used.
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    critical_speed: float | None
    hunting_frequency: float | None
    critical_eigenvalue: complex | None
    conicity: float
    notes: tuple[str, ...] = ()

    @property
    def least_damped(self) -> np.ndarray:
        return self.eigenvalues[:, 0]

    @property
    def damping_ratios(self) -> np.ndarray:
        """Damping ratio of the least-damped eigenvalue at each speed."""
        s = self.least_damped
        return -s.real / np.maximum(np.abs(s), 1e-300)

    def eigenvalue_records(self) -> list[dict]:
        """Every eigenvalue with ``imag >= 0`` at every speed: speed_m_s, real, imag, damping_ratio."""
        out = []
        for v, row in zip(self.speeds, self.eigenvalues):
            for s in row:
                if s.imag >= 0:
                    out.append({"speed_m_s": float(v), "real": float(s.real), "imag": float(s.imag),
                                "damping_ratio": float(-s.real / abs(s)) if abs(s) > 0 else 0.0})
        return out

    def to_dict(self) -> dict:
        return {"speeds_m_s": self.speeds.tolist(), "least_damped_real": self.least_damped.real.tolist(),
                "least_damped_imag": self.least_damped.imag.tolist(), "damping_ratio": self.damping_ratios.tolist(),
                "critical_speed_m_s": self.critical_speed, "hunting_frequency_hz": self.hunting_frequency,
                "conicity": self.conicity, "notes": list(self.notes)}

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame({"speed_m_s": self.speeds, "real_1_s": self.least_damped.real,
                             "imag_rad_s": self.least_damped.imag, "damping_ratio": self.damping_ratios})


def _sorted_eigenvalues(vehicle: RailVehicle) -> np.ndarray:
    s = np.linalg.eigvals(vehicle.linearize().a)
    return s[np.argsort(-s.real, kind="stable")]


def linear_stability(vehicle: RailVehicle, speeds, linear_contact) -> LinearStability:
    """Eigenvalues of ``vehicle`` with ``linear_contact`` and linear creep at each of ``speeds``
    (m/s, ascending); the linear critical speed by Brent's method on the largest real part."""
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or len(speeds) < 2 or np.any(np.diff(speeds) <= 0) or speeds[0] <= 0:
        raise ValueError("speeds must be at least two ascending values above 0 m/s")

    def at(v):
        return vehicle.at_speed(v, creep_law="linear", contact=linear_contact)

    eig = np.array([_sorted_eigenvalues(at(v)) for v in speeds])
    growth = eig[:, 0].real
    notes = []
    critical = frequency = eigenvalue = None
    if growth[0] >= 0:
        notes.append(f"unstable already at the lowest speed {speeds[0]:g} m/s (largest real part {growth[0]:.3g} 1/s)")
    else:
        up = np.flatnonzero(growth >= 0)
        if len(up):
            k = int(up[0])

            def g(v):
                return float(_sorted_eigenvalues(at(v))[0].real)

            critical = float(brentq(g, speeds[k - 1], speeds[k], xtol=1e-6, rtol=1e-10))
            s = _sorted_eigenvalues(at(critical))[0]
            eigenvalue = complex(s)
            frequency = float(abs(s.imag) / (2 * math.pi))
            if abs(s.imag) < 1e-6:
                notes.append("the eigenvalue crossing zero is real: a divergence, not hunting")
        else:
            notes.append(f"stable over the whole range (up to {speeds[-1]:g} m/s)")
    return LinearStability(speeds, eig, critical, frequency, eigenvalue, float(linear_contact.conicity), tuple(notes))


# ------------------------------------------------------------------------ simulation
def simulate_vehicle(vehicle: RailVehicle, x0, duration: float, step: float, record_every: int = 10):
    """``(t, x)`` of :meth:`RailVehicle.simulate` (compiled fixed-step RK4)."""
    t, x, _ = vehicle.simulate(x0, duration, step, record_every)
    return t, x


@dataclass(frozen=True)
class NonlinearRun:
    speed: float
    first_amplitude: float  # m, largest half peak-to-peak wheelset lateral motion in the first window
    last_amplitude: float  # m, in the last window
    unstable: bool
    min_normal_force: float = math.nan  # N, least wheel normal force of the run (< 0: outside the model)


@dataclass(frozen=True)
class NonlinearStability:
    """Bisection on decay or growth of a lateral disturbance (module notes)."""

    critical_speed: float | None
    disturbance: float
    duration: float
    step: float
    runs: tuple[NonlinearRun, ...]
    notes: tuple[str, ...] = ()

    def bifurcation(self) -> tuple[np.ndarray, np.ndarray]:
        """Speeds (m/s) and last-window amplitudes (m) of the runs, by speed."""
        runs = sorted(self.runs, key=lambda r: r.speed)
        return np.array([r.speed for r in runs]), np.array([r.last_amplitude for r in runs])

    def to_dict(self) -> dict:
        return {"critical_speed_m_s": self.critical_speed, "disturbance_m": self.disturbance,
                "duration_s": self.duration, "step_s": self.step,
                "runs": [{"speed_m_s": r.speed, "first_amplitude_m": r.first_amplitude,
                          "last_amplitude_m": r.last_amplitude, "unstable": r.unstable} for r in self.runs],
                "notes": list(self.notes)}


def _amplitudes(v: RailVehicle, t, x, window):
    """Largest half peak-to-peak of the wheelsets' lateral displacement in the window after the
    first half window, and in the last window (m)."""
    cols = [v.coordinate(w, "y") for w in v.wheelset_names]
    y = x[:, cols]
    early = (t > 0.5 * window) & (t <= 1.5 * window)
    late = t >= t[-1] - window
    return float(0.5 * np.ptp(y[early], axis=0).max()), float(0.5 * np.ptp(y[late], axis=0).max())


def _least_normal_force(out) -> float:
    from ._vehicle_kernel import N_SIDE

    return float(out[:, ::N_SIDE].min())  # normal_force is the first field of each wheel's block


def _run(vehicle: RailVehicle, speed, disturbance, duration, step, window, growth) -> NonlinearRun:
    v = vehicle.at_speed(speed)
    x0 = v.rest_state()
    x0[v.coordinate(v.wheelset_names[0], "y")] = disturbance
    t, x, out = v.simulate(x0, duration, step, 10)
    first, last = _amplitudes(v, t, x, window)
    return NonlinearRun(float(speed), first, last, bool(last >= growth * first and last > 1e-5), _least_normal_force(out))


def nonlinear_critical_speed(vehicle: RailVehicle, low: float, high: float, *, disturbance: float = 5e-3,
                             duration: float = 8.0, step: float = 5e-4, window: float = 1.0, growth: float = 0.5,
                             tolerance: float = 0.5) -> NonlinearStability:
    """Bisection between ``low`` and ``high`` (m/s) on the decay of a ``disturbance`` (m) of the
    leading wheelset (module notes); ``growth``: the last-window amplitude over the first one at
    or above which a run counts as unstable (0.5: an oscillation that holds on)."""
    runs = []

    def run(v):
        r = _run(vehicle, v, disturbance, duration, step, window, growth)
        runs.append(r)
        return r

    notes = []
    lo, hi = run(low), run(high)
    if lo.unstable:
        notes.append(f"unstable already at the lower speed {low:g} m/s")
        return NonlinearStability(None, disturbance, duration, step, tuple(runs), tuple(notes))
    if not hi.unstable:
        notes.append(f"stable up to the upper speed {high:g} m/s")
        return NonlinearStability(None, disturbance, duration, step, tuple(runs), tuple(notes))
    a, b = low, high
    while b - a > tolerance:
        mid = 0.5 * (a + b)
        if run(mid).unstable:
            b = mid
        else:
            a = mid
    unloaded = sorted(r.speed for r in runs if r.min_normal_force < 0)
    if unloaded:
        notes.append("a wheel's normal force went below zero (flange climbing or lift-off, which the rigid contact does "
                     "not model) in the runs at " + ", ".join(f"{v:.4g}" for v in unloaded) + " m/s: those runs count as "
                     "unstable but their motion is outside the model")
    return NonlinearStability(0.5 * (a + b), disturbance, duration, step, tuple(runs), tuple(notes))


@dataclass(frozen=True)
class BifurcationDiagram:
    """Limit-cycle amplitude vs speed by continuation downwards: the first speed starts from the
    disturbance, each next one from the state the previous speed ended in. ``amplitudes`` (m):
    the largest half peak-to-peak wheelset lateral motion in the last ``window`` s at each speed;
    ``sustained``: that amplitude is at least half the one of the window after the speed change
    and above ``floor`` m. ``critical_speed``: the lowest speed of the sustained branch reached
    from above (the ramp-down estimate of the non-linear critical speed), None if the first speed
    already decays."""

    speeds: np.ndarray
    amplitudes: np.ndarray
    sustained: np.ndarray
    critical_speed: float | None
    duration: float
    floor: float
    least_normal_force: np.ndarray | None = None  # N per speed (< 0: a wheel unloaded, outside the model)

    def to_dict(self) -> dict:
        return {"speeds_m_s": self.speeds.tolist(), "amplitudes_m": self.amplitudes.tolist(),
                "least_normal_force_n": None if self.least_normal_force is None else self.least_normal_force.tolist(),
                "sustained": self.sustained.tolist(), "critical_speed_m_s": self.critical_speed,
                "duration_per_speed_s": self.duration, "floor_m": self.floor}


def bifurcation_diagram(vehicle: RailVehicle, high: float, low: float, speed_step: float, *, disturbance: float = 5e-3,
                        duration: float = 4.0, step: float = 5e-4, window: float = 1.0,
                        floor: float = 5e-5) -> BifurcationDiagram:
    """Continuation from ``high`` down to ``low`` (m/s) in steps of ``speed_step`` (see
    :class:`BifurcationDiagram`); stops one speed after the oscillation died out."""
    speeds, amplitudes, sustained, least = [], [], [], []
    state = None
    critical = None
    v_now = float(high)
    while v_now >= low - 1e-9:
        v = vehicle.at_speed(v_now)
        if state is None:
            state = v.rest_state()
            state[v.coordinate(v.wheelset_names[0], "y")] = disturbance
        t, x, out = v.simulate(state, duration, step, 10)
        state = x[-1]
        first, last = _amplitudes(v, t, x, window)
        alive = bool(last >= 0.5 * first and last > floor)
        least.append(_least_normal_force(out))
        speeds.append(v_now)
        amplitudes.append(last)
        sustained.append(alive)
        if alive:
            critical = v_now
        else:
            break
        v_now -= speed_step
    return BifurcationDiagram(np.array(speeds), np.array(amplitudes), np.array(sustained), critical, duration, floor,
                              np.array(least))


@dataclass(frozen=True)
class CriticalSpeedResult:
    """The ``critical_speed`` analysis of a rail-vehicle case."""

    linear: LinearStability
    nonlinear: NonlinearStability | None
    notes: tuple[str, ...] = field(default=())
    bifurcation: BifurcationDiagram | None = None

    def document(self, case_name: str) -> dict:
        """The ``--json`` document of issue 14."""
        return {"case": case_name, "linear_critical_speed_m_s": self.linear.critical_speed,
                "hunting_frequency_hz": self.linear.hunting_frequency,
                "nonlinear_critical_speed_m_s": None if self.nonlinear is None else self.nonlinear.critical_speed,
                "eigenvalues": self.linear.eigenvalue_records()}

    def to_dict(self) -> dict:
        return {"linear": self.linear.to_dict(), "nonlinear": None if self.nonlinear is None else self.nonlinear.to_dict(),
                "bifurcation": None if self.bifurcation is None else self.bifurcation.to_dict(), "notes": list(self.notes)}

    def to_pandas(self):
        return self.linear.to_pandas()


def critical_speed_analysis(vehicle: RailVehicle, spec) -> CriticalSpeedResult:
    """The ``analyses.critical_speed`` of a case (:class:`~mechsim.case.rail_vehicle.CriticalSpeedSpec`)
    on ``vehicle``: the linear contact is the vehicle's cone, or the table's equivalent cone at
    ``spec.amplitude`` (EN 15302 harmonic conicity, unless ``spec.conicity`` is given)."""
    from .conicity import equivalent_conicity
    from .vehicle import ConicalContact, TableContact

    contact = vehicle.contact
    notes = []
    if isinstance(contact, TableContact):
        table = contact.table
        if spec.conicity is not None:
            lam = float(spec.conicity)
            notes.append(f"linearised with the case's conicity {lam:.4g}")
        else:
            lam = float(equivalent_conicity(table.grid, table.column("delta_r"), [spec.amplitude]).tan_gamma_e[0])
            notes.append(f"linearised with the table's equivalent conicity {lam:.4g} at {spec.amplitude * 1e3:g} mm "
                         "(EN 15302 harmonic)")
        linear_contact = contact.linear(spec.amplitude, lam)
    else:
        linear_contact = contact if spec.conicity is None else replace(contact, conicity=float(spec.conicity))
    speeds = np.linspace(spec.speeds[0], spec.speeds[1], spec.points)
    linear = linear_stability(vehicle, speeds, linear_contact)
    nonlinear = diagram = None
    if spec.nonlinear is not None:
        n = spec.nonlinear
        nonlinear = nonlinear_critical_speed(vehicle, n.low, n.high, disturbance=n.disturbance, duration=n.duration,
                                             step=n.step, tolerance=n.tolerance)
        diagram = bifurcation_diagram(vehicle, n.high, n.low, n.speed_step, disturbance=n.disturbance,
                                      duration=n.duration, step=n.step)
        if diagram.least_normal_force is not None and np.any(diagram.least_normal_force < 0):
            bad = diagram.speeds[diagram.least_normal_force < 0]
            notes.append("bifurcation diagram: a wheel's normal force went below zero (flange climbing or lift-off, "
                         f"outside the rigid-contact model) at {bad.min():.4g} to {bad.max():.4g} m/s: start the "
                         "continuation lower (nonlinear.high)")
        if diagram.critical_speed is None:
            notes.append(f"bifurcation diagram: the oscillation already decays at {n.high:g} m/s")
        elif diagram.sustained.all():
            notes.append(f"bifurcation diagram: the oscillation is sustained down to the lowest speed {n.low:g} m/s")
    else:
        notes.append("non-linear critical speed not computed (no analyses.critical_speed.nonlinear, or --linear-only)")
    return CriticalSpeedResult(linear, nonlinear, tuple(notes), diagram)
