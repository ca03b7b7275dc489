r"""Motors and drives: how a command becomes a force or torque on the mechanics.

Each actuator contributes at most one state to the plant and a linear law

    x_a' = self_gain * x_a + speed_gain * w + command_gain * c        (if it has a state)
    F    = output_state * x_a + output_command * c                    (force on the model input)

with ``w`` the velocity conjugate to the driven input (a rotor speed, or the relative velocity
of a linear motor's primary). Saturations act on the command; the modified BLDC model adds one
smooth non-linear term (the commutation voltage drop).

PM BLDC motor, six-step commutation (Hetmanczyk, Stenzel, Grzesik, seed 000)
-----------------------------------------------------------------------------
Constant-current equivalent model (their eqs. 11-14): two phases conduct in series, so

    U_d = 2 R I_d + 2 K_fp w,     T_e = 2 K_fp I_d,

a DC motor with resistance 2R, inductance 2L and constant 2 K_fp.

Modified model (their eqs. 6-10, DESIGN.md). During a commutation the current in the switched
phase does not jump but rises exponentially through L, which costs an extra voltage. Their
commutation coefficient k_q = U_dx / U_R compares it with the resistive drop; with the motor
speed taken constant during a commutation (their key assumption) it is k_q = m p w L / (4 pi R):
m p commutations per mechanical revolution (m phases, p pole pairs), each losing a flux-time
area proportional to L I. The voltage equation becomes U_d = 2 R I (1 + k_q) + 2 K_fp w, i.e.

    U_d = (2 R + m p L |w| / (2 pi)) I + 2 K_fp w.

Solving for w with T_e = 2 K_fp I gives the paper's form

    w = w_i / (1 + k_ch T_e),   w_i = (U_d - R T_e / K_fp) / (2 K_fp),   k_ch = m p L / (8 pi K_fp^2),

since (m p L / 2 pi) * T_e / (2 K_fp)^2 = k_ch T_e. Dynamically mechsim keeps the armature
inductance 2L of the equivalent circuit: 2L dI/dt = U_d - (2R + m p L |w|/(2 pi)) I - 2 K_fp w.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case import schema as s
from ..errors import ModelError


@dataclass(frozen=True)
class ActuatorModel:
    """Numbers of an actuator in the form above (SI)."""

    kind: str
    has_state: bool
    state_name: str
    state_unit: str
    self_gain: float
    speed_gain: float
    command_gain: float
    output_state: float
    output_command: float
    command_name: str
    command_unit: str
    max_command: float | None  # symmetric static limit of the command
    # synchronous motors: the current limit shrinks with speed (back-EMF against the bus voltage)
    voltage_limit: float | None = None
    resistance: float = 0.0
    back_emf: float = 0.0
    max_current: float | None = None  # limit on a current loop's set-point (DC, BLDC)
    commutation_coefficient: float = 0.0  # modified BLDC: m p L / (2 pi) / (2 L) on dI/dt

    @property
    def current_gain(self) -> float:
        """Amperes per unit of the actuator state (DC and BLDC motors: the state is the current)."""
        return 1.0


def actuator_model(spec, *, motor_model: str | None = None, force_unit: str = "N") -> ActuatorModel:
    """Reduce an actuator spec of the case to :class:`ActuatorModel`."""
    if isinstance(spec, s.ForceSourceSpec):
        if spec.time_constant > 0:
            return ActuatorModel("force_source", True, "actuator_force", force_unit, -1.0 / spec.time_constant, 0.0,
                                 spec.gain / spec.time_constant, 1.0, 0.0, "command", spec.command_unit, spec.max_command)
        return ActuatorModel("force_source", False, "", "", 0.0, 0.0, 0.0, 0.0, spec.gain, "command", spec.command_unit, spec.max_command)
    if isinstance(spec, s.SynchronousMotorSpec):
        k_e = spec.back_emf_constant if spec.back_emf_constant is not None else spec.torque_constant
        common = dict(command_name="current_setpoint", command_unit="A", max_command=spec.max_current,
                      voltage_limit=spec.supply_voltage, resistance=spec.resistance, back_emf=k_e)
        if spec.current_time_constant > 0:
            tau = spec.current_time_constant
            return ActuatorModel("synchronous", True, "motor_force" if force_unit == "N" else "motor_torque", force_unit,
                                 -1.0 / tau, 0.0, spec.torque_constant / tau, 1.0, 0.0, **common)
        return ActuatorModel("synchronous", False, "", "", 0.0, 0.0, 0.0, 0.0, spec.torque_constant, **common)
    if isinstance(spec, s.DcMotorSpec):
        k_e = spec.back_emf_constant if spec.back_emf_constant is not None else spec.torque_constant
        return ActuatorModel("dc_motor", True, "motor_current", "A", -spec.resistance / spec.inductance,
                             -k_e / spec.inductance, 1.0 / spec.inductance, spec.torque_constant, 0.0,
                             "voltage", "V", spec.supply_voltage, max_current=spec.max_current)
    if isinstance(spec, s.BldcMotorSpec):
        chosen = motor_model or spec.model
        resistance, inductance, constant = bldc_equivalent(spec)
        commutation = 0.0
        if chosen == "modified":
            commutation = spec.phases * spec.pole_pairs * spec.phase_inductance / (2 * math.pi) / inductance
        return ActuatorModel("bldc", True, "motor_current", "A", -resistance / inductance, -constant / inductance,
                             1.0 / inductance, constant, 0.0, "voltage", "V", spec.supply_voltage,
                             max_current=spec.max_current, commutation_coefficient=commutation)
    raise ModelError(f"unknown actuator {type(spec).__name__}")


def bldc_equivalent(spec: s.BldcMotorSpec) -> tuple[float, float, float]:
    """(resistance 2R, inductance 2L, constant 2 K_fp) of the constant-current equivalent DC motor."""
    return 2 * spec.phase_resistance, 2 * spec.phase_inductance, 2 * spec.phase_constant


def commutation_slope(spec: s.BldcMotorSpec) -> float:
    """k_ch = m p L / (8 pi K_fp^2) [1/(N*m)] of the modified BLDC model."""
    return spec.phases * spec.pole_pairs * spec.phase_inductance / (8 * math.pi * spec.phase_constant**2)


@dataclass(frozen=True, eq=False)
class TorqueSpeedCurves:
    """Static characteristics w(T) at several supply voltages, one row per voltage."""

    motor: str
    voltages: np.ndarray  # V
    torque: np.ndarray  # N*m, shared grid
    speed: np.ndarray  # rad/s, (len(voltages), len(torque)); NaN beyond stall
    models: tuple[str, ...]  # one name per row block when several models are compared
    speed_by_model: dict[str, np.ndarray]

    def to_pandas(self):
        import pandas as pd

        columns = {"torque [N*m]": self.torque}
        for model, speeds in self.speed_by_model.items():
            for v, row in zip(self.voltages, speeds):
                columns[f"{model} {v:g} V speed [rpm]"] = row * 60 / (2 * math.pi)
        return pd.DataFrame(columns)

    def to_dict(self) -> dict:
        return {
            "motor": self.motor,
            "voltages_v": self.voltages.tolist(),
            "no_load_speed_rpm": {m: (speeds[:, 0] * 60 / (2 * math.pi)).tolist() for m, speeds in self.speed_by_model.items()},
            "stall_torque_nm": {
                m: [float(self.torque[np.nanargmin(np.where(row > 0, row, np.nan))]) if np.any(row > 0) else 0.0 for row in speeds]
                for m, speeds in self.speed_by_model.items()
            },
        }


def torque_speed(spec, voltages, max_torque: float | None = None, points: int = 60) -> TorqueSpeedCurves:
    """Steady-state speed against load torque at each supply voltage (L plays no role in steady state).

    DC motor and constant-current BLDC: w = (U - R_eq T / k) / k_e. Modified BLDC:
    w = w_i / (1 + k_ch T). Synchronous motor: the base speed at which the voltage runs out,
    w = (U - R T / k_t) / k_e. Speeds below zero (beyond stall) are clipped to zero.
    """
    voltages = np.asarray(voltages, dtype=float)
    if isinstance(spec, s.BldcMotorSpec):
        resistance, _, constant = bldc_equivalent(spec)
        stall = voltages.max() * constant / resistance
        torque = np.linspace(0.0, max_torque or stall, points)
        base = (voltages[:, None] - resistance * torque[None, :] / constant) / constant
        modified = base / (1 + commutation_slope(spec) * torque[None, :])
        by_model = {"constant_current": np.clip(base, 0.0, None), "modified": np.clip(modified, 0.0, None)}
        return TorqueSpeedCurves("bldc", voltages, torque, by_model[spec.model], tuple(by_model), by_model)
    if isinstance(spec, s.DcMotorSpec):
        k_e = spec.back_emf_constant if spec.back_emf_constant is not None else spec.torque_constant
        stall = voltages.max() * spec.torque_constant / spec.resistance
        torque = np.linspace(0.0, max_torque or stall, points)
        speed = np.clip((voltages[:, None] - spec.resistance * torque[None, :] / spec.torque_constant) / k_e, 0.0, None)
        return TorqueSpeedCurves("dc_motor", voltages, torque, speed, ("dc_motor",), {"dc_motor": speed})
    if isinstance(spec, s.SynchronousMotorSpec):
        k_e = spec.back_emf_constant if spec.back_emf_constant is not None else spec.torque_constant
        peak = spec.torque_constant * spec.max_current
        torque = np.linspace(0.0, max_torque or peak, points)
        speed = np.clip((voltages[:, None] - spec.resistance * torque[None, :] / spec.torque_constant) / k_e, 0.0, None)
        speed[:, torque > peak] = np.nan
        return TorqueSpeedCurves("synchronous", voltages, torque, speed, ("synchronous",), {"synchronous": speed})
    raise ModelError("a torque-speed characteristic needs a motor actuator (dc_motor, bldc or synchronous)")
