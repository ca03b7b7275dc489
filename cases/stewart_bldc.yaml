# The seed-002 Stewart platform with a seed-000 drive in every leg: a PM BLDC motor on a 5 mm
# ball screw under a cascade (position, speed and current loops), tracking a heave + roll
# trajectory of the platform through inverse kinematics.
name: stewart_bldc
description: |
  Platform as in stewart_platform.yaml (seed 002; see there what is the seed's and what was
  chosen). Each leg is the linear actuator of Hetmanczyk, Stenzel, Grzesik (Przeglad
  Elektrotechniczny 2015, seed 000) with the numbers of bldc_linear_actuator.yaml: from the
  paper K_fp = 26 mV*s/rad (K_m = 52 mN*m/A), 4 pole pairs, 3 phases, U_DC = 24 V, rotor
  43.7e-6 kg*m^2, loss torque 0.04 N*m, pitch 5 mm; CHOSEN there: R = 0.12 ohm, L = 0.25 mH,
  clutch 10e-6 and screw 8e-6 kg*m^2 (so 61.7e-6 kg*m^2 about the screw axis), current limit
  12 A, cascade gains, the 200 Hz position loop (10 1/s) over 2 kHz speed and current loops.
  CHOSEN here: the legs are rigid and the screw carries the leg (no nut friction of its own);
  full velocity feed-forward in the position loop (2 pi / pitch); the trajectory: heave 10 mm at 0.5 Hz and roll
  (about x) 2 deg at 0.25 Hz added to the initial pose, 2 s; HHT alpha -0.1, one step per
  controller sample (0.5 ms). The drives start at zero current under the platform's weight:
  the largest motor current (10.4 A) and the largest tracking error (0.15 mm) of the run are in
  its first 20 ms, while the loops take up the load.
model:
  type: stewart
  gravity: [0, -9.81, 0]
  up: y
  base: {radius: 0.27 m, angles: [-10 deg, 10 deg, 110 deg, 130 deg, 230 deg, 250 deg]}
  platform:
    radius: 0.15 m
    angles: [-49.5 deg, 49.5 deg, 70.5 deg, 169.5 deg, 190.5 deg, 289.5 deg]
    mass: 1.79 kg
    inertia: [0.01006875 kg*m^2, 0.0201375 kg*m^2, 0.01006875 kg*m^2]
    height: 0.3565 m
  legs:
    lower: {mass: 0.3 kg, radius: 15 mm, length: 0.25 m}
    upper: {mass: 0.2 kg, radius: 10 mm, length: 0.25 m}
  drive:
    pose:
      y: {type: sine, amplitude: 10 mm, frequency: 0.5 Hz}
      rx: {type: sine, amplitude: 2 deg, frequency: 0.25 Hz}
  actuators: {rotor_inertia: 61.7e-6 kg*m^2, pitch: 5 mm, loss_torque: 0.04 N*m}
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
  # stroke error [m] -> motor speed set-point [rad/s]: 10 1/s times 2*pi/pitch = 12566 (rad/s)/m;
  # the feed-forward of the stroke rate [m/s] to the motor speed is 2*pi/pitch = 1256.6 (rad/s)/(m/s)
  position: {measured: stroke, gain: 12566, velocity_feedforward: 1256.6, max_velocity: 188.5, sample_time: 0.005 s}
  speed: {measured: motor_speed, structure: PI, kp: 0.24, ti: 0.02 s}
  current: {kp: 1.0, ti: 0.002 s}
analyses:
  simulate:
    name: heave_roll
    duration: 2 s
    output_step: 1 ms
    solver: {method: hht, alpha: -0.1, step: 0.5 ms}
