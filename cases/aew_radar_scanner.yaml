# AEW radar scanner, elevation axis (Qamar, "Interactive Non-Linear Effects in 3 DoF Dynamic
# Systems", seed 003): DC drive, backlash gear, cross strut, elevation gimbal and aerial,
# back plate and azimuth gimbal taking the drive's reaction.
name: aew_radar_scanner
description: |
  The paper gives the structure (Figs. 1-2, eqs. 1-5), the non-linear elements and the
  result to look for, not the numbers: after a 0.1 rad elevation step the drive current
  responds at once while the gimbals and the aerial move only after the backlash is crossed
  (the paper observed 0.53 s), and the back-plate oscillation appears in the cross strut and
  in the drive current. Every value here is CHOSEN to be plausible for such a scanner:
  DC drive R 1.2 ohm, L 2 mH, k_t = k_e 0.08 N*m/A, rotor 1.5e-4 kg*m^2, viscous 1e-4
  N*m*s/rad, Coulomb 0.02 N*m, 28 V supply, 8 A current limit; gear ratio 160 with a total
  backlash of 20 mrad at the crescent gear; crescent gear 2 kg*m^2 at radius 0.3 m; cross strut
  3 kg between two 5e6 N/m links; elevation gimbal 8 kg*m^2 with end stops at +-0.4 rad;
  aerial 40 kg*m^2 on 4e5 N*m/rad with air drag 5 N*m/(rad/s)^2 (velocity-power damping,
  exponent 2); back plate 5 kg*m^2 on the azimuth gimbal (2e5 N*m/rad), azimuth gimbal
  30 kg*m^2 held by its locked drive (1e6 N*m/rad).
  Control at 1 kHz: P position loop on the elevation encoder (16 bit), elevation rate limit
  0.02 rad/s (3.2 rad/s at the motor), PI speed loop on the motor tachometer, PI current
  loop. The drive's stator sits on the back plate, so the motor torque reacts on it and the
  back-EMF sees the rotor speed relative to the back plate. Crossing half the backlash
  (10 mrad) at the limited rate takes 10 mrad / 0.02 rad/s = 0.5 s.
model:
  type: lumped
  bodies:
    - {name: rotor, inertia: 1.5e-4 kg*m^2}
    - {name: crescent, inertia: 2.0 kg*m^2}
    - {name: strut, mass: 3.0 kg}
    - {name: elevation, inertia: 8.0 kg*m^2}
    - {name: aerial, inertia: 40.0 kg*m^2}
    - {name: back_plate, inertia: 5.0 kg*m^2}
    - {name: azimuth, inertia: 30.0 kg*m^2}
  couplings:
    # gear mesh pinion-crescent: elongation theta_rotor/N - theta_crescent, with backlash
    - {name: gear_mesh, between: [rotor, crescent], ratio: [0.00625, 1.0], kind: torsional,
       stiffness: 2.0e5 N*m/rad, damping: 50 N*m*s/rad, backlash: 0.020}
    # cross strut: linear links from the crescent (x = 0.3 m * theta) and to the elevation gimbal
    - {name: strut_lower, between: [crescent, strut], ratio: [0.3, 1.0], kind: linear, stiffness: 5.0e6 N/m, damping: 300 N*s/m}
    - {name: strut_upper, between: [strut, elevation], ratio: [1.0, 0.3], kind: linear, stiffness: 5.0e6 N/m, damping: 300 N*s/m}
    - {name: aerial_mount, between: [elevation, aerial], stiffness: 4.0e5 N*m/rad, damping: 200 N*m*s/rad}
    - {name: back_plate_mount, between: [azimuth, back_plate], stiffness: 2.0e5 N*m/rad, damping: 20 N*m*s/rad}
    - {name: azimuth_drive, between: [ground, azimuth], stiffness: 1.0e6 N*m/rad, damping: 500 N*m*s/rad}
    # the crescent's elevation bearing
    - {name: elevation_bearing, between: [ground, crescent], damping: 2.0 N*m*s/rad}
  friction:
    - {between: [back_plate, rotor], viscous: 1.0e-4 N*m*s/rad, coulomb: 0.02 N*m}
  dampers:
    - {body: aerial, coefficient: 5.0, exponent: 2.0}
  end_stops:
    - {body: elevation, min: -0.4, max: 0.4, stiffness: 1.0e6 N*m/rad, damping: 1.0e3 N*m*s/rad}
  inputs:
    - {name: drive_torque, torque_between: [back_plate, rotor]}
  outputs:
    - {name: elevation_angle, position_of: elevation}
    - {name: motor_speed, velocity_of: rotor}
    - {name: aerial_angle, position_of: aerial}
actuator:
  type: dc_motor
  input: drive_torque
  resistance: 1.2 ohm
  inductance: 2 mH
  torque_constant: 0.08 N*m/A
  supply_voltage: 28 V
  max_current: 8 A
control:
  type: cascade
  sample_time: 0.001 s
  position: {measured: elevation_angle, gain: 320, max_velocity: 3.2, resolution: 9.587e-5}
  speed: {measured: motor_speed, structure: PI, kp: 0.05, ti: 0.05 s}
  current: {kp: 4.0, ti: 0.002 s}
analyses:
  modal: {}
  simulate:
    name: step_0.1rad
    duration: 8.0 s
    reference: {type: step, value: 0.1, time: 0.2 s}
