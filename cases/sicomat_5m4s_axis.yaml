# SICOMAT 5M4S axis in closed loop: linear synchronous motor, current loop, PI speed and P
# position loops of a CNC at 8 kHz, trapezoidal move (Gautier et al., AIM 2001, section IV).
name: sicomat_5m4s_axis
description: |
  The 5M4S mechanics of sicomat_5m4s.yaml (same masses, stiffnesses and damping; see that
  file for which digits of the paper are damaged and how they were read, damping included)
  with its drive:
  a double linear synchronous motor acting between secondary and primary, its current loop
  reduced to a first-order lag (SICOMAT II.D), a CNC cascade of a PI speed loop and a P
  position loop sampled at 8 kHz with one sample of computation delay (II.E), and feedback
  from the linear-scale head (position and velocity).
  CHOSEN (the paper does not give them): force constant 120 N/A, peak current 40 A, current
  loop time constant 0.2 ms, DC bus 560 V, winding resistance 1.5 ohm, position resolution
  0.1 um, and the move: 0.1 m at 0.5 m/s and 5 m/s^2. The gains are the paper's frequency
  approach applied to the rigid axis (moving mass 130.35 kg): speed crossover
  2*pi*80.6/4 = 127 rad/s with 45 deg phase margin, kp = m*w/k_t = 138 A/(m/s) (the speed
  loop commands the current set-point), ti = 1/w = 7.9 ms, position gain 33.5 1/s;
  `mechsim tune` refines them on the full model.
model:
  type: lumped
  bodies:
    - {name: structure, mass: 3667 kg}
    - {name: secondary, mass: 232 kg}
    - {name: primary, mass: 92.35 kg}
    - {name: sensor, mass: 27.2 kg}
    - {name: load, mass: 10.8 kg}
  couplings:
    - {name: k_structure, between: [ground, structure], stiffness: 1.0e9 N/m, damping: 9.5e4 N*s/m}
    - {name: k_secondary, between: [structure, secondary], stiffness: 1.0e12 N/m, damping: 7.7e5 N*s/m}
    - {name: k_sensor, between: [primary, sensor], stiffness: 3.8e8 N/m, damping: 4.6548e3 N*s/m}
    - {name: k_load, between: [primary, load], stiffness: 1.0e7 N/m, damping: 0.89e3 N*s/m}
  friction:
    - {between: [secondary, primary], viscous: 88.0 N*s/m, coulomb: 42 N}
  inputs:
    - {name: motor_force, force_between: [secondary, primary]}
  outputs:
    - {name: load_position, position_of: load}
    - {name: sensor_position, position_of: sensor}
    - {name: sensor_velocity, velocity_of: sensor}
actuator:
  type: synchronous
  input: motor_force
  torque_constant: 120 N/A
  current_time_constant: 0.0002 s
  max_current: 40 A
  supply_voltage: 560 V
  resistance: 1.5 ohm
control:
  type: cascade
  sample_time: 125e-6 s
  delay: 1
  position: {measured: sensor_position, gain: 33.5, resolution: 1.0e-7 m}
  speed: {measured: sensor_velocity, structure: PI, kp: 138, ti: 0.0079 s}
analyses:
  modal: {}
  frequency: {}
  tune: {method: frequency, c_speed: 4, c_position: 16, phase_margin_speed: 45 deg, phase_margin_position: 60 deg, gain_margin_db: 6}
  simulate:
    name: trapezoid
    duration: 1.0 s
    reference: {type: trapezoid, distance: 0.1 m, max_velocity: 0.5, max_acceleration: 5.0, time: 0.05 s}
