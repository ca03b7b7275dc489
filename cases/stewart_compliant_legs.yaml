# The seed-002 Stewart platform on compliant legs: its natural frequencies on the legs' axial
# stiffness (the load-dependent geometric stiffness of gravity included), and its response to a
# force step on one leg.
name: stewart_compliant_legs
description: |
  Platform, legs and joint circles as in stewart_platform.yaml (seed 002; see there what is the
  seed's and what was chosen), with universal joints at the base (they lock each leg's spin
  about its own axis).
  CHOSEN: leg axial stiffness 2e6 N/m and damping 200 N*s/m (a ball-screw actuator of this size;
  the seed's legs are rigid); a 10 N step on leg 1 at 20 ms, 0.4 s (HHT at 0.2 ms). Modes are about the static
  equilibrium under gravity, in the platform's six pose coordinates.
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
  base_joint: universal
  legs:
    lower: {mass: 0.3 kg, radius: 15 mm, length: 0.25 m}
    upper: {mass: 0.2 kg, radius: 10 mm, length: 0.25 m}
    stiffness: 2.0e6 N/m
    damping: 200 N*s/m
analyses:
  modal: {}
  simulate:
    name: leg1_step
    duration: 0.4 s
    output_step: 1 ms
    solver: {method: hht, alpha: -0.1, step: 0.2 ms}
    disturbances:
      - {input: leg1_actuator, signal: {type: step, value: 10 N, time: 20 ms}}
