r"""Curving of a rail vehicle: runs on a circular curve reached through a transition, with cant.

Each run simulates the vehicle (compiled fixed-step RK4, its own contact table and creep law)
from straight-track centring through a straight, the transition (curvature and cant linear in
distance) and the circular curve, and reports the **quasi-static** state on the curve (the mean
over the last ``settle`` seconds): each wheelset's lateral displacement and yaw, each wheel's
lateral and vertical rail forces ``Y``, ``Q``, the derailment quotient ``Y/Q`` (largest over the
run, on the wheel where ``|Y|/Q`` is largest), the wear numbers ``T gamma`` (creep work per
distance, N), and the force balance: in steady curving the rail forces on all wheels carry the
lateral force the curve asks of the whole vehicle,

    sum Y = M (V^2 / R cos c - g sin c)        (c: cant towards the curve centre)

(``M``: the vehicle's mass), zero at the balance speed ``V^2 = g R tan c``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .vehicle import GRAVITY, RailVehicle, curve_track

__all__ = ["CurvingRun", "CurvingResult", "curving_run"]


@dataclass(frozen=True)
class CurvingRun:
    """One run on a curve (module notes). Lengths m, angles rad, forces N."""

    name: str
    radius: float
    cant: float
    speed: float
    time: np.ndarray
    wheelsets: tuple[str, ...]
    lateral: np.ndarray  # (n_t, n_w) wheelset lateral displacement (m)
    yaw: np.ndarray  # (n_t, n_w) (rad)
    y_force: np.ndarray  # (n_t, n_w, 2) Y of left, right wheel
    q_force: np.ndarray  # (n_t, n_w, 2) Q
    wear: np.ndarray  # (n_t, n_w, 2) T gamma (N)
    steady: dict  # quasi-static values on the curve
    notes: tuple[str, ...] = ()

    @property
    def balance_speed(self) -> float:
        return math.sqrt(GRAVITY * self.radius * math.tan(abs(self.cant)))

    def to_dict(self) -> dict:
        return {"name": self.name, "radius_m": self.radius, "cant_rad": self.cant, "speed_m_s": self.speed,
                "balance_speed_m_s": self.balance_speed, "steady": self.steady, "notes": list(self.notes)}

    def to_pandas(self):
        import pandas as pd

        data = {"time [s]": self.time}
        for k, w in enumerate(self.wheelsets):
            data[f"{w}.y [m]"] = self.lateral[:, k]
            data[f"{w}.yaw [rad]"] = self.yaw[:, k]
            for s, side in enumerate(("left", "right")):
                data[f"{w}.{side}.Y [N]"] = self.y_force[:, k, s]
                data[f"{w}.{side}.Q [N]"] = self.q_force[:, k, s]
                data[f"{w}.{side}.wear_number [N]"] = self.wear[:, k, s]
        return pd.DataFrame(data)


@dataclass(frozen=True)
class CurvingResult:
    runs: dict[str, CurvingRun]

    def to_dict(self) -> dict:
        return {name: run.to_dict() for name, run in self.runs.items()}

    def tables(self) -> dict:
        return {f"curving_{name}": run.to_pandas() for name, run in self.runs.items()}


def curving_run(vehicle: RailVehicle, *, name: str, radius: float, cant: float, speed: float, transition: float,
                straight: float = 20.0, duration: float | None = None, step: float = 5e-4, settle: float = 1.0,
                record_every: int = 20, direction: str = "left") -> CurvingRun:
    """Simulate ``vehicle`` at ``speed`` onto a curve of ``radius`` and ``cant`` (module notes);
    ``duration`` defaults to the time to reach the full curve with the last wheelset plus 3 s."""
    bodies_x = [b.position[0] for b in vehicle.bodies]
    rear = min(bodies_x)
    track = curve_track(radius=radius, cant=cant, transition=transition, straight=straight + max(bodies_x),
                        length=1e6, direction=direction)
    v = vehicle.at_speed(speed, track=track)
    if duration is None:
        duration = (straight + max(bodies_x) - rear + transition) / speed + settle + 3.0
    t, x, out = v.simulate(v.rest_state(), duration, step, record_every)
    names = v.wheelset_names
    from ._vehicle_kernel import N_OUT, OUT_FIELDS

    ny = OUT_FIELDS.index("lateral_force")
    nq = OUT_FIELDS.index("vertical_force")
    nwear = OUT_FIELDS.index("wear_number")
    side = len(OUT_FIELDS)
    nw = len(names)
    lateral = np.column_stack([x[:, v.coordinate(w, "y")] for w in names])
    yaw = np.column_stack([x[:, v.coordinate(w, "yaw")] for w in names])
    per = out.reshape(len(t), nw, N_OUT)
    y_force = np.stack([per[:, :, ny], per[:, :, side + ny]], axis=2)
    q_force = np.stack([per[:, :, nq], per[:, :, side + nq]], axis=2)
    wear = np.stack([per[:, :, nwear], per[:, :, side + nwear]], axis=2)
    last = t >= t[-1] - settle
    total_mass = sum(b.mass for b in v.bodies)
    sign = 1.0 if direction == "left" else -1.0
    demand = total_mass * (speed * speed / radius * math.cos(cant) - GRAVITY * math.sin(abs(cant))) * sign
    loaded = q_force > 0
    quotient = np.zeros_like(q_force)
    quotient[loaded] = np.abs(y_force[loaded]) / q_force[loaded]
    steady = {
        "wheelset_lateral_m": lateral[last].mean(axis=0).tolist(),
        "wheelset_yaw_rad": yaw[last].mean(axis=0).tolist(),
        "y_force_n": y_force[last].mean(axis=0).tolist(),
        "q_force_n": q_force[last].mean(axis=0).tolist(),
        "wear_number_n": wear[last].mean(axis=0).tolist(),
        "max_y_over_q": float(np.max(quotient)),
        "min_q_n": float(q_force.min()),
        "sum_y_n": float(y_force[last].sum(axis=(1, 2)).mean()),
        "sum_y_expected_n": float(demand),
        "steady_spread_m": float(np.ptp(lateral[last], axis=0).max()),
    }
    notes = []
    if steady["steady_spread_m"] > 0.5e-3:
        notes.append(f"not steady on the curve: wheelset lateral motion spans {steady['steady_spread_m'] * 1e3:.2g} mm "
                     f"in the last {settle:g} s (hunting or still settling); the 'steady' values are means")
    mismatch = abs(steady["sum_y_n"] - demand)
    if mismatch > 0.05 * max(abs(demand), 1.0e3):
        notes.append(f"the lateral force balance is off by {mismatch / 1e3:.3g} kN (sum Y {steady['sum_y_n'] / 1e3:.4g} kN, "
                     f"Newton {demand / 1e3:.4g} kN): not quasi-static over the last {settle:g} s")
    if not np.all(loaded):
        k = int(np.argmax(~loaded.any(axis=(1, 2)) | ~loaded.all(axis=(1, 2))))
        notes.append(f"a wheel lost its load (Q <= 0, least {q_force.min():.3g} N) at t = {t[k]:.3g} s: Y/Q is taken "
                     "over the loaded wheels only; the rigid contact holds the wheel on the rail (no lift-off modelled)")
    return CurvingRun(name, radius, cant, speed, t, names, lateral, yaw, y_force, q_force, wear, steady, tuple(notes))
