r"""CNC cascade controller (SICOMAT II.E; EMPS eq. 6), in plant coordinates.

Position loop (P, optional feed-forward):   v_set = K_v (r - y_pos) + k_ff,v dr/dt, |v_set| <= v_max
Speed loop, error e = v_set - y_vel:
    PI:  u = kp e + I,   I += kp T/ti e          (forward Euler, as a CNC computes it)
    IP:  u = I - kp y_vel,   I += kp T/ti e
    P:   u = kp e                                  (EMPS: kv (kp (r - q) - q'), with y_vel from a FIR)
    u += k_ff,a d2r/dt2
Current loop (DC/BLDC motors): the speed loop's u is a current set-point (limited to the drive's
max current); a PI gives the voltage.
The command saturates (static limit, or the back-EMF limit of a synchronous motor); with
clamping anti-windup the integrator stops while the command is saturated in the direction of the
error. A computation delay of n samples holds each command n samples before it is applied.

All loops are sampled (zero-order hold) at integer multiples of the fastest loop's period; a
controller without a sample time is continuous.
"""

from __future__ import annotations

import functools

import math
from dataclasses import dataclass

import numpy as np

from ..case import schema as s
from ..errors import ModelError
from .plant import Plant


@dataclass(frozen=True, eq=False)
class PositionLoop:
    row: np.ndarray
    gain: float
    velocity_feedforward: float
    acceleration_feedforward: float
    max_velocity: float | None
    period: float | None
    resolution: float | None
    output: str


@dataclass(frozen=True, eq=False)
class SpeedLoop:
    row: np.ndarray  # velocity row, or the position row when derived from position
    from_position: str | None  # None, "backward", "fir2"
    structure: str
    kp: float
    ti: float | None
    anti_windup: bool
    period: float | None
    resolution: float | None  # quantization of the position it is derived from
    output: str


@dataclass(frozen=True, eq=False)
class CurrentLoop:
    row: np.ndarray
    kp: float
    ti: float
    period: float | None
    max_current: float | None


@dataclass(frozen=True, eq=False)
class CascadeController:
    position: PositionLoop | None
    speed: SpeedLoop
    current: CurrentLoop | None
    sample_time: float | None
    delay: int
    command_limit: float | None  # symmetric limit of what the controller sends the actuator

    @property
    def continuous(self) -> bool:
        return self.sample_time is None

    @functools.cached_property  # asked for by every loop's tick count; the controller is immutable
    def base_period(self) -> float | None:
        periods = [p for p in (self.position.period if self.position else None, self.speed.period,
                               self.current.period if self.current else None) if p is not None]
        return min(periods) if periods else None

    def ticks(self, period: float | None) -> int:
        """A loop's period in base periods (1 for a continuous controller)."""
        base = self.base_period
        if period is None or base is None:
            return 1
        ratio = period / base
        rounded = round(ratio)
        if abs(ratio - rounded) > 1e-6 * ratio:
            raise ModelError(f"loop period {period:g} s is not a multiple of the fastest loop period {base:g} s")
        return int(rounded)


def build_controller(spec: s.ControlSpec, plant: Plant) -> CascadeController:
    """The numbers of a case's ``control`` section against a plant (rows from named outputs)."""
    actuator = plant.actuator
    if actuator is None:
        raise ModelError("control needs an actuator to act through")
    sample = spec.sample_time

    def period(own: float | None) -> float | None:
        if own is not None and sample is None:
            raise ModelError("a loop has a sample_time but control has none (continuous); give control.sample_time")
        return own if own is not None else sample

    position = None
    if spec.position is not None:
        p = spec.position
        position = PositionLoop(plant.output_row(p.measured), p.gain, p.velocity_feedforward, p.acceleration_feedforward,
                                p.max_velocity, period(p.sample_time), p.resolution, p.measured)
    v = spec.speed
    if v.structure in ("PI", "IP") and v.ti is None:
        raise ModelError(f"speed loop structure {v.structure} needs ti")
    if v.from_position is not None:
        if position is None:
            raise ModelError("speed.from_position needs a position loop to take the position from")
        row, resolution, output = position.row, position.resolution, position.output
    else:
        row = plant.output_row(v.measured)
        if np.any(row[: plant.n_dof]):
            raise ModelError(f"speed.measured {v.measured!r} is a position; name a velocity output or use from_position")
        resolution, output = None, v.measured
    speed = SpeedLoop(row, v.from_position, v.structure, v.kp, v.ti if v.structure != "P" else None,
                      v.anti_windup == "clamping", period(v.sample_time), resolution, output)
    current = None
    if spec.current is not None:
        if actuator.kind not in ("dc_motor", "bldc"):
            raise ModelError("a current loop needs a dc_motor or bldc actuator (a synchronous motor has its own)")
        c = spec.current
        current = CurrentLoop(plant.current_row, c.kp, c.ti, period(c.sample_time), actuator.max_current)
    if sample is None and spec.delay:
        raise ModelError("a computation delay needs a sampled controller (control.sample_time)")
    controller = CascadeController(position, speed, current, sample, spec.delay, actuator.max_command)
    # validate the rates now, so a bad period is a clear error before anything runs
    for loop_period in (position.period if position else None, speed.period, current.period if current else None):
        controller.ticks(loop_period)
    if position is not None and speed.period is not None and position.period is not None and position.period < speed.period:
        raise ModelError("the position loop cannot run faster than the speed loop")
    return controller


def speed_dependent_limits(actuator, omega: float) -> tuple[float, float]:
    """Command bounds (lo, hi) of a synchronous motor at speed ``omega``: the current that the
    bus voltage can still push against the back-EMF, within the peak current."""
    i_max = actuator.max_command if actuator.max_command is not None else math.inf
    if actuator.voltage_limit is None or actuator.resistance <= 0:
        return -i_max, i_max
    u, r, ke = actuator.voltage_limit, actuator.resistance, actuator.back_emf
    hi = min(i_max, max(0.0, (u - ke * omega) / r))
    lo = -min(i_max, max(0.0, (u + ke * omega) / r))
    return lo, hi
