r"""The CNC cascade controller (SICOMAT II.E; EMPS eq. 6), written once.

Position loop (P, optional feed-forward):   v_set = K_v (r - y_pos) + k_ff,v dr/dt, |v_set| <= v_max
Speed loop, error e = v_set - y_vel:
    PI:  u = kp e + I,   dI/dt = kp/ti e
    IP:  u = I - kp y_vel,   dI/dt = kp/ti e
    P:   u = kp e                                  (EMPS: kv (kp (r - q) - q'), with y_vel from a FIR)
    u += k_ff,a d2r/dt2
Current loop (DC/BLDC motors): the speed loop's u is a current set-point (limited to the drive's
max current); a PI gives the voltage.
The command saturates within the actuator's limits (:func:`mechsim.models.motor.command_limits`);
with clamping anti-windup an integrator stops while the command is saturated in the direction of
its error. A computation delay of n samples holds each command n samples before it is applied.

:func:`cascade_law` is that law: from the measurements and the state it gives the command and the
integrators' rates. A sampled controller (:func:`cascade_tick`) integrates the rates by forward
Euler -- as a CNC computes it -- runs each loop at its own multiple of the base period, derives
the speed from the quantized position where asked (backward difference or two-tap FIR) and delays
the command; a continuous controller integrates the rates with the plant. Every solver calls these
two functions: the compiled sampled loop, the reference solver, and frequency analysis, which
linearises the tick by probing it with unit vectors (:meth:`CascadeController.linearised` removes
the limits and the quantization first).

The parameters and the state are numpy record arrays of one element (:data:`PARAMETERS`,
:data:`STATE`), so compiled code reads them by field name. Three samples of a PI speed loop
(kp = 2, ti = 0.1 s at 1 kHz) with a unit speed error:

>>> import math
>>> import numpy as np
>>> from mechsim.control.cascade import PARAMETERS, STATE, SpeedStructure, cascade_tick
>>> p, st = np.zeros(1, PARAMETERS).view(np.recarray)[0], np.zeros(1, STATE).view(np.recarray)[0]
>>> p.structure, p.kp, p.ki, p.speed_period = SpeedStructure.PI, 2.0, 2.0 / 0.1, 1e-3
>>> p.position_ticks = p.speed_ticks = p.current_ticks = 1
>>> [round(cascade_tick(p, st, np.zeros(0), k, 0.0, 0.0, 0.0, -10.0, 10.0, 1.0, 0.0, 0.0, 0.0, math.nan, math.nan), 6)
...  for k in range(3)]
[2.0, 2.02, 2.04]
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np

from ..case import schema as s
from ..errors import ModelError
from ..solvers._jit import inline_jit


class SpeedStructure(IntEnum):
    P = 0
    PI = 1
    IP = 2


class SpeedEstimate(IntEnum):
    """Where the speed feedback comes from."""

    MEASURED = 0  # a velocity output
    BACKWARD = 1  # (q_k - q_k-1) / T of the quantized position
    FIR2 = 2  # (q_k - q_k-2) / (2 T): the two-tap FIR filter, then a difference


# numba reads these by name; align=True keeps every field on its natural boundary
PARAMETERS = np.dtype([
    ("has_position", np.int64), ("position_gain", float), ("velocity_feedforward", float),
    ("acceleration_feedforward", float), ("max_velocity", float), ("resolution", float), ("position_ticks", np.int64),
    ("structure", np.int64), ("estimate", np.int64), ("kp", float), ("ki", float), ("anti_windup", np.int64),
    ("speed_period", float), ("speed_ticks", np.int64),
    ("has_current", np.int64), ("current_kp", float), ("current_ki", float), ("current_period", float),
    ("max_current", float), ("current_ticks", np.int64),
    ("delay", np.int64),
], align=True)

STATE = np.dtype([
    ("position_measured", float),  # y_pos as the controller sees it (quantized)
    ("position_output", float),  # the position loop's output before a break-point injection
    ("speed_setpoint", float),  # v_set applied to the speed loop
    ("speed_measured", float),  # y_vel
    ("speed_error", float),
    ("speed_output", float),  # the speed loop's output before a break-point injection
    ("speed_integrator", float),
    ("speed_rate", float),  # d(speed_integrator)/dt, zero while anti-windup holds it
    ("current_setpoint", float),
    ("current_integrator", float),
    ("current_rate", float),
    ("command_unsaturated", float),
    ("command", float),  # saturated, before the delay
    ("previous_position", float),  # q_k-1 of the speed estimate
    ("position_before", float),  # q_k-2
], align=True)

# the controller internals every simulation records, in this order (signal names of the result)
INTERNALS = ("position_measured", "speed_setpoint", "speed_measured", "speed_integrator", "command_unsaturated",
             "current_setpoint")


@inline_jit
def _clip(value, lo, hi):
    return min(max(value, lo), hi)


@inline_jit
def _quantize(value, resolution):
    if resolution > 0.0:
        return math.floor(value / resolution + 0.5) * resolution
    return value


@inline_jit
def cascade_law(p, st, y_position, speed_reading, current, lo, hi, r, r_rate, r_acceleration, offset,
                run_position, run_speed, run_current, inject_setpoint, inject_output):
    """The command of the cascade (saturated to ``[lo, hi]``, before the delay) from the measurements.

    ``y_position``: the position feedback; ``speed_reading``: the velocity feedback, or the position
    the speed is derived from; ``current``: the motor current; ``r, r_rate, r_acceleration``: the
    reference and its derivatives; ``offset``: added to the command. Loops whose ``run_*`` flag is
    False keep their previous outputs (multi-rate). ``inject_setpoint`` / ``inject_output``
    (NaN: none) replace the position loop's output / the speed loop's output after they are
    computed and stored (``position_output``, ``speed_output``): frequency analysis breaks the
    loops there. The state ``st`` receives the internals and the integrators' rates.
    """
    if p.has_position == 1 and run_position:
        y = _quantize(y_position, p.resolution)
        st.position_measured = y
        setpoint = _clip(p.position_gain * (r - y) + p.velocity_feedforward * r_rate, -p.max_velocity, p.max_velocity)
        st.position_output = setpoint
        if not math.isnan(inject_setpoint):
            setpoint = inject_setpoint
        st.speed_setpoint = setpoint
    if run_speed:
        if p.estimate == SpeedEstimate.MEASURED:
            measured = speed_reading
        else:
            yq = _quantize(speed_reading, p.resolution)
            if p.estimate == SpeedEstimate.BACKWARD:
                measured = (yq - st.previous_position) / p.speed_period
            else:
                measured = (yq - st.position_before) / (2.0 * p.speed_period)
            st.position_before = st.previous_position
            st.previous_position = yq
        st.speed_measured = measured
        if p.has_position != 1:
            st.speed_setpoint = r
        error = st.speed_setpoint - measured
        st.speed_error = error
        if p.structure == SpeedStructure.P:
            u = p.kp * error
        elif p.structure == SpeedStructure.PI:
            u = p.kp * error + st.speed_integrator
        else:
            u = st.speed_integrator - p.kp * measured
        if p.has_position == 1:
            u += p.acceleration_feedforward * r_acceleration
        st.speed_output = u
        if not math.isnan(inject_output):
            u = inject_output
        if p.has_current == 1:
            limit_lo, limit_hi = -p.max_current, p.max_current
            st.current_setpoint = _clip(u, limit_lo, limit_hi)
        else:
            u += offset
            limit_lo, limit_hi = lo, hi
            st.command_unsaturated = u
            st.command = _clip(u, lo, hi)
        windup = p.anti_windup == 1 and ((u > limit_hi and error > 0.0) or (u < limit_lo and error < 0.0))
        st.speed_rate = 0.0 if (p.structure == SpeedStructure.P or windup) else p.ki * error
    if p.has_current == 1 and run_current:
        error = st.current_setpoint - current
        u = p.current_kp * error + st.current_integrator + offset
        st.command_unsaturated = u
        st.command = _clip(u, lo, hi)
        windup = (u > hi and error > 0.0) or (u < lo and error < 0.0)
        st.current_rate = 0.0 if windup else p.current_ki * error
    return st.command


@inline_jit
def cascade_tick(p, st, delay_line, k, y_position, speed_reading, current, lo, hi, r, r_rate, r_acceleration, offset,
                 inject_setpoint, inject_output):
    """One sample ``k`` of the sampled cascade: :func:`cascade_law` for the loops due at this tick,
    forward-Euler integrators, then the computation delay. Returns the command applied over the
    sample (the one computed ``delay`` ticks ago; ``delay_line`` holds the pending ones, oldest
    first)."""
    # a loop runs at every multiple of its period; single-rate loops skip the integer division
    run_position = p.position_ticks == 1 or k % p.position_ticks == 0
    run_speed = p.speed_ticks == 1 or k % p.speed_ticks == 0
    run_current = p.current_ticks == 1 or k % p.current_ticks == 0
    command = cascade_law(p, st, y_position, speed_reading, current, lo, hi, r, r_rate, r_acceleration, offset,
                          run_position, run_speed, run_current, inject_setpoint, inject_output)
    if run_speed:
        st.speed_integrator += st.speed_rate * p.speed_period
    if p.has_current == 1 and run_current:
        st.current_integrator += st.current_rate * p.current_period
    count = delay_line.shape[0]
    if count == 0:
        return command
    applied = delay_line[0]
    for i in range(count - 1):
        delay_line[i] = delay_line[i + 1]
    delay_line[count - 1] = command
    return applied


@inline_jit
def record_internals(st, row):
    """Copy :data:`INTERNALS` of the state into ``row`` (the order of that tuple)."""
    row[0] = st.position_measured
    row[1] = st.speed_setpoint
    row[2] = st.speed_measured
    row[3] = st.speed_integrator
    row[4] = st.command_unsaturated
    row[5] = st.current_setpoint


# --------------------------------------------------------------------------------- definition
@dataclass(frozen=True, eq=False)
class PositionLoop:
    row: np.ndarray  # position feedback = row @ x
    gain: float  # K_v [1/s, or per the measured coordinates]
    velocity_feedforward: float
    acceleration_feedforward: float
    max_velocity: float | None
    period: float | None
    resolution: float | None  # encoder quantization [m or rad per count]
    output: str  # the model output measured


@dataclass(frozen=True, eq=False)
class SpeedLoop:
    row: np.ndarray  # velocity row, or the position row when derived from position
    rate_row: np.ndarray  # the rate of that reading (its velocity row; = row when measured)
    estimate: SpeedEstimate
    structure: SpeedStructure
    kp: float
    ti: float | None  # [s]
    anti_windup: bool
    period: float | None
    resolution: float | None  # quantization of the position it is derived from
    output: str

    @property
    def from_position(self) -> bool:
        return self.estimate != SpeedEstimate.MEASURED


@dataclass(frozen=True, eq=False)
class CurrentLoop:
    row: np.ndarray
    kp: float  # [V/A]
    ti: float  # [s]
    period: float | None
    max_current: float | None  # [A]


@dataclass(frozen=True, eq=False)
class CascadeController:
    """The numbers of a cascade against a plant (measurement rows from its named outputs)."""

    position: PositionLoop | None
    speed: SpeedLoop
    current: CurrentLoop | None
    sample_time: float | None  # None: continuous
    delay: int  # samples

    @property
    def continuous(self) -> bool:
        return self.sample_time is None

    @functools.cached_property
    def base_period(self) -> float | None:
        """The fastest loop's period [s] (None when continuous)."""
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
        if abs(ratio - rounded) > 1e-6 * ratio:  # periods written in decimals: a multiple to 1 ppm
            raise ModelError(f"loop period {period:g} s is not a multiple of the fastest loop period {base:g} s")
        return int(rounded)

    @property
    def rows(self) -> np.ndarray:
        """(3, n): the measurement rows of position, speed reading and current (zeros if absent)."""
        n = self.speed.row.shape[0]
        return np.vstack([self.position.row if self.position else np.zeros(n), self.speed.row,
                          self.current.row if self.current else np.zeros(n)])

    def parameters(self) -> np.recarray:
        """The :data:`PARAMETERS` record (an array of one) the compiled law reads."""
        params = np.zeros(1, PARAMETERS).view(np.recarray)
        rec = params[0]
        base = self.base_period
        p, v, c = self.position, self.speed, self.current
        if p is not None:
            rec.has_position = 1
            rec.position_gain, rec.velocity_feedforward, rec.acceleration_feedforward = (
                p.gain, p.velocity_feedforward, p.acceleration_feedforward)
            rec.max_velocity = p.max_velocity if p.max_velocity is not None else math.inf
            rec.resolution = p.resolution or 0.0
        else:
            rec.max_velocity = math.inf
        rec.position_ticks = self.ticks(p.period) if p is not None else 1
        rec.structure, rec.estimate = int(v.structure), int(v.estimate)
        rec.kp = v.kp
        rec.ki = v.kp / v.ti if v.ti else 0.0
        rec.anti_windup = 1 if v.anti_windup else 0
        rec.speed_period = v.period if v.period is not None else (base or 0.0)
        rec.speed_ticks = self.ticks(v.period)
        rec.max_current = math.inf
        rec.current_ticks = 1
        if c is not None:
            rec.has_current = 1
            rec.current_kp, rec.current_ki = c.kp, c.kp / c.ti
            rec.current_period = c.period if c.period is not None else (base or 0.0)
            rec.max_current = c.max_current if c.max_current is not None else math.inf
            rec.current_ticks = self.ticks(c.period)
        rec.delay = self.delay
        return params

    def initial_state(self, x0: np.ndarray) -> np.recarray:
        """The :data:`STATE` record at rest, with a position history consistent with the initial
        velocity, so that a speed derived from position starts right."""
        state = np.zeros(1, STATE).view(np.recarray)
        if self.speed.from_position and self.base_period is not None:
            rec = state[0]
            y0 = float(self.speed.row @ x0)
            v0 = float(self.speed.rate_row @ x0)
            period = self.speed.period if self.speed.period is not None else self.base_period
            rec.previous_position, rec.position_before = y0 - v0 * period, y0 - 2 * v0 * period
        return state

    def linearised(self) -> "CascadeController":
        """The same controller without limits and quantization (what frequency analysis probes)."""
        position = replace(self.position, max_velocity=None, resolution=None) if self.position else None
        speed = replace(self.speed, resolution=None)
        current = replace(self.current, max_current=None) if self.current else None
        return replace(self, position=position, speed=speed, current=current)

    def signals(self, internals: np.ndarray, reference: np.ndarray, units: dict[str, str], command_unit: str) -> list:
        """(name, unit, values, description) of the recorded internals and the reference, with the
        units of the measured outputs (``units``: output name -> unit)."""
        speed_unit = units[self.speed.output] + ("/s" if self.speed.from_position else "")
        column = {name: internals[:, i] for i, name in enumerate(INTERNALS)}
        out = []
        if self.position is not None:
            position_unit = units[self.position.output]
            out += [("position_reference", position_unit, reference[:, 0], "position set-point"),
                    ("position_reference_rate", f"{position_unit}/s", reference[:, 1], "set-point velocity"),
                    ("position_measured", position_unit, column["position_measured"], "position feedback (quantized)"),
                    ("position_error", position_unit, reference[:, 0] - column["position_measured"], "set-point minus feedback")]
            setpoint = column["speed_setpoint"]
        else:
            out.append(("speed_reference", speed_unit, reference[:, 0], "speed set-point"))
            setpoint = reference[:, 0]
        out += [("speed_setpoint", speed_unit, setpoint, "speed loop set-point"),
                ("speed_measured", speed_unit, column["speed_measured"], "speed feedback")]
        if self.speed.structure != SpeedStructure.P:
            out.append(("speed_integrator", command_unit if self.current is None else "A", column["speed_integrator"],
                        "speed loop integral term"))
        out.append(("command_unsaturated", command_unit, column["command_unsaturated"], "controller output before saturation"))
        if self.current is not None:
            out.append(("current_setpoint", "A", column["current_setpoint"], "current loop set-point"))
        return out


def build_controller(spec: s.ControlSpec, plant) -> CascadeController:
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
    structure = SpeedStructure[v.structure]
    if structure != SpeedStructure.P and v.ti is None:
        raise ModelError(f"speed loop structure {v.structure} needs ti")
    estimate = {None: SpeedEstimate.MEASURED, "backward": SpeedEstimate.BACKWARD, "fir2": SpeedEstimate.FIR2}[v.from_position]
    if estimate != SpeedEstimate.MEASURED:
        if position is None:
            raise ModelError("speed.from_position needs a position loop to take the position from")
        if sample is None:
            raise ModelError("speed from position differences needs a sampled controller (control.sample_time)")
        row, resolution, output = position.row, position.resolution, position.output
    else:
        row = plant.output_row(v.measured)
        if plant.is_position_row(row):
            raise ModelError(f"speed.measured {v.measured!r} is a position; name a velocity output or use from_position")
        resolution, output = None, v.measured
    rate_row = plant.position_to_velocity(row) if estimate != SpeedEstimate.MEASURED else row
    speed = SpeedLoop(row, rate_row, estimate, structure, v.kp, v.ti if structure != SpeedStructure.P else None,
                      v.anti_windup == "clamping", period(v.sample_time), resolution, output)
    current = None
    if spec.current is not None:
        if actuator.kind not in ("dc_motor", "bldc"):
            raise ModelError("a current loop needs a dc_motor or bldc actuator (a synchronous motor has its own)")
        c = spec.current
        current = CurrentLoop(plant.current_row, c.kp, c.ti, period(c.sample_time), actuator.max_current)
    if sample is None and spec.delay:
        raise ModelError("a computation delay needs a sampled controller (control.sample_time)")
    if sample is None and position is not None and position.resolution:
        raise ModelError("encoder quantization needs a sampled controller (control.sample_time)")
    controller = CascadeController(position, speed, current, sample, spec.delay)
    # validate the rates now, so a bad period is a clear error before anything runs
    for loop_period in (position.period if position else None, speed.period, current.period if current else None):
        controller.ticks(loop_period)
    if position is not None and speed.period is not None and position.period is not None and position.period < speed.period:
        raise ModelError("the position loop cannot run faster than the speed loop")
    return controller
