# Linear actuator of a 6-DOF parallel manipulator: PM BLDC motor on a ball screw
# (Hetmanczyk, Stenzel, Grzesik, "Selected aspects of design and modelling of linear actuator
# based on PM BLDC motor", Przeglad Elektrotechniczny 2015).
name: bldc_linear_actuator
description: |
  One leg of the paper's 6-DOF manipulator: a Dunkermotoren BG75x50PI PM BLDC motor drives a
  ball screw through a clutch; the screw moves the translation mechanism of the actuator.
  From the paper: U_n = 24 V, p = 4 pole pairs (3 phases, six-step commutation),
  K_m = 52 mN*m/A = 2*K_fp with K_fp = 26 mV*s/rad, J_M = 43.7e-6 kg*m^2, loss torque
  0.04 N*m (printed ",4"), ball screw pitch 5 mm, stroke 335 mm; the test moved the unloaded
  actuator over about 330 mm.
  CHOSEN (digits damaged or not given): phase resistance 0.12 ohm and inductance 0.25 mH
  (DESIGN.md), clutch 10e-6 and screw 8e-6 kg*m^2, moving mass of the translation mechanism
  1.5 kg, nut viscous friction 20 N*s/m, position loop 10 1/s at 200 Hz (the master
  controller over CAN), PI speed loop (about 200 rad/s) and PI current loop (2000 rad/s) at
  2 kHz in the drive, current limit 12 A, speed limit 1800 rpm (0.15 m/s of stroke). The actuator stands vertically: the moving part
  carries its weight (1.5 kg * 9.81 m/s^2).
  Two runs of the same 0.33 m move: the constant-current equivalent model and the modified
  model with the commutation slope k_ch = m p L / (8 pi K_fp^2); then the static torque-speed
  curves at 24, 16 and 8 V (the paper's Figs. 11-12).
model:
  type: lumped
  bodies:
    - {name: rotor, inertia: 43.7e-6 kg*m^2}
    - {name: clutch, inertia: 10.0e-6 kg*m^2}
    - {name: screw, inertia: 8.0e-6 kg*m^2}
    - {name: slider, mass: 1.5 kg}
  transmissions:
    - {driver: rotor, driven: clutch, gear_ratio: 1}
    - {driver: rotor, driven: screw, gear_ratio: 1, loss: 0.04 N*m}
    - {driver: screw, driven: slider, pitch: 5 mm}
  friction:
    - {body: slider, viscous: 20 N*s/m}
  inputs:
    - {name: motor_torque, torque_on: rotor}
    - {name: weight, force_on: slider}
  outputs:
    - {name: stroke, position_of: slider}
    - {name: motor_speed, velocity_of: rotor}
actuator:
  type: bldc
  input: motor_torque
  phase_resistance: 0.12 ohm
  phase_inductance: 0.25 mH
  phase_constant: 26 mV*s/rad
  pole_pairs: 4
  phases: 3
  supply_voltage: 24 V
  max_current: 12 A
  model: modified
control:
  type: cascade
  sample_time: 0.0005 s
  # the position loop turns a stroke error [m] into a motor speed set-point [rad/s]:
  # 10 1/s times 2*pi/pitch = 12566 (rad/s)/m; 1800 rpm = 188.5 rad/s
  position: {measured: stroke, gain: 12566, max_velocity: 188.5, sample_time: 0.005 s}
  speed: {measured: motor_speed, structure: PI, kp: 0.24, ti: 0.02 s}
  current: {kp: 1.0, ti: 0.002 s}
analyses:
  simulate:
    - name: constant_current
      duration: 3.0 s
      motor_model: constant_current
      reference: {type: step, value: 0.33 m, time: 0.1 s}
      disturbances:
        - {input: weight, signal: {type: constant, value: -14.715 N}}
    - name: modified
      duration: 3.0 s
      motor_model: modified
      reference: {type: step, value: 0.33 m, time: 0.1 s}
      disturbances:
        - {input: weight, signal: {type: constant, value: -14.715 N}}
  torque_speed:
    voltages: [24, 16, 8]
