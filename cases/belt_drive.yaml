# An ordinary belt drive: a BLDC motor, a 3:1 belt reduction onto a 20 mm pulley and a compliant belt
# pulling a 5 kg carriage. Tuned by SICOMAT's frequency approach from its first flexible mode.
name: belt_drive
description: |
  A plain two-mass belt drive (values chosen, not from a machine): motor rotor 2e-4 kg*m^2, 3:1
  belt reduction onto a 20 mm pulley (x = 0.02 m * theta / 3), belt stiffness 2e5 N/m with 20 N*s/m,
  5 kg carriage with 5 N*s/m viscous friction. The seed-000 BLDC motor (constant-current model)
  with a PI current loop; PI speed loop on the motor speed, P position loop on the carriage, all at
  8 kHz. The first flexible mode is 46.2 Hz, so SICOMAT's frequency approach puts the speed loop at
  2 pi 46.2 / 4 = 72.6 rad/s with 45 deg of phase margin; the gains below are its result
  (`mechsim tune cases/belt_drive.yaml -o ...`), simulated on a 50 mm move.
model:
  type: lumped
  bodies:
    - {name: motor, inertia: 2.0e-4 kg*m^2}
    - {name: carriage, mass: 5 kg}
  couplings:
    - {name: belt, between: [motor, carriage], ratio: [6.6667e-3, 1.0], kind: linear, stiffness: 2.0e5 N/m, damping: 20 N*s/m}
  friction:
    - {body: carriage, viscous: 5 N*s/m}
  inputs:
    - {name: T, torque_on: motor}
  outputs:
    - {name: x_carriage, position_of: carriage}
    - {name: w_motor, velocity_of: motor}
actuator: {type: bldc, input: T, phase_resistance: 0.12 ohm, phase_inductance: 0.25 mH, phase_constant: 26 mV*s/rad,
           pole_pairs: 4, supply_voltage: 24 V, max_current: 12 A, model: constant_current}
control:
  type: cascade
  sample_time: 125 us
  position: {measured: x_carriage, gain: 2490.6}
  speed: {measured: w_motor, structure: PI, kp: 0.46834, ti: 14.49 ms}
  current: {kp: 1.0, ti: 2 ms}
analyses:
  modal: {}
  frequency: {}
  tune: {method: frequency}
  simulate:
    name: move
    duration: 0.6 s
    reference: {type: trapezoid, distance: 50 mm, max_velocity: 0.5, max_acceleration: 5.0, time: 0.02 s}
