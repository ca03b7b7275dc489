# EMPS: Electro-Mechanical Positioning System (Janot, Gautier, Brunot, "Data Set and Reference
# Models of EMPS", Nonlinear System Identification Benchmarks 2019). Estimation record, read from
# a CAN capture: the record re-encoded into CAN frames (cases/data/README.md).
name: emps_can
description: |
  The EMPS test bench: a Maxon DC motor driving a load through a ball screw, a prismatic joint
  in position control. Model of the benchmark's eqs. (1)-(7) with the published IDIM-LS
  parameters: M = 95.1089 kg, Fv = 203.5034 N*s/m, Fc = 20.3935 N, offset = -3.1648 N
  (tau = M qdd + Fv qd + Fc sign(qd) + offset, so +3.1648 N acts on the load).
  Controller (eq. 6, 1 kHz dSPACE): v = kp*kv*(qr - q) - kv*qd_f with kp = 160.18 1/s,
  kv = 243.45 V/(m/s), qd_f from the two-tap FIR filter then a difference, saturated at 10 V;
  force = gtau*v with the drive gain gtau = 35.15065 N/V (constant stored in the .mat file).
  The encoder gives 50000 counts per screw revolution; the recorded qm moves in steps of
  5e-8 m, which is the quantization applied to the simulated feedback.
  Reference: the measured set-point qg of data/DATA_EMPS.mat. The record starts while the
  load is already moving: the initial position and velocity are the first sample of qm and
  (qm[1] - qm[0]) / 1 ms.
model:
  type: lumped
  bodies:
    - {name: load, mass: 95.1089 kg}
  friction:
    - {body: load, viscous: 203.5034 N*s/m, coulomb: 20.3935 N}
  inputs:
    - {name: force, force_on: load}
    - {name: offset, force_on: load}
  outputs:
    - {name: position, position_of: load}
    - {name: velocity, velocity_of: load}
    - {name: acceleration, acceleration_of: load}
actuator: {type: force_source, input: force, gain: 35.15065188248547, max_command: 10, command_unit: V}
control:
  type: cascade
  sample_time: 0.001 s
  position: {measured: position, gain: 160.18, resolution: 5.0e-8 m}
  speed: {from_position: fir2, structure: P, kp: 243.45}
analyses:
  simulate:
    name: estimation
    reference: {type: table, file: data/DATA_EMPS.mat, time: t, value: qg}
    disturbances:
      - {input: offset, signal: {type: constant, value: 3.1648 N}}
    initial:
      position: {load: 7.45e-6}      # qm[0]
      velocity: {load: 6.85e-3}      # (qm[1] - qm[0]) / 1 ms
measurement:
  # The EMPS estimation record re-encoded from the measurements into CAN frames as the drive
  # would send them (emps_drive.dbc: position in int32 encoder counts, vir in int16 mV, 1 kHz,
  # the command 0.2 ms after the feedback); the BLF stores absolute times, time zero is its
  # first frame. The command frames are put on the feedback frames' times by the nearest frame:
  # vir of sample k is sent 0.2 ms after qm of sample k.
  file: data/emps_reencoded_from_measurements.blf
  dbc: data/emps_drive.dbc
  base_signal: position
  merge: nearest
  signals:
    position: {source: EMPS_FEEDBACK.position}
    velocity: {source: EMPS_FEEDBACK.position, derive: velocity, filter: {order: 4, cutoff: 100 Hz}}
    acceleration: {source: EMPS_FEEDBACK.position, derive: acceleration, filter: {order: 4, cutoff: 100 Hz}}
    force: {source: EMPS_COMMAND.vir, scale: 35.15065188248547, unit: N}   # gtau [N/V] * vir [V]
# The paper's numbers on the estimation record, as in emps.yaml: the CAN path must not cost accuracy.
acceptance:
  position: {max_relative_error: 0.0138 %, tube: {time: 1 ms, value: 0.02 mm, max_outside: 0.01}}
  velocity: {max_relative_error: 0.229 %}
  acceleration: {max_relative_error: 8.60 %}
  force: {max_relative_error: 5.85 %}
