# The 6-6 Stewart platform of El-Badawy & Youssef, "On modeling and simulation of 6 degrees of
# freedom Stewart platform mechanism using multibody dynamics approach", ECCOMAS Multibody
# Dynamics 2013 (seed 002): 13 rigid bodies, index-3 DAE, HHT, joint reactions.
name: stewart_platform
description: |
  The seed's platform driven by its Table 2: leg strokes 0.02, -0.06, 0.02, -0.02, 0.08,
  -0.02 m times sin(t) (1/(2 pi) Hz), for 12.5 s (two periods of 2 pi s).
  From the seed (legible): Y up, gravity along -Y; base joint circle radius 0.27 (printed
  "0.27 cm"; taken as m); platform mass 1.79 kg (printed "1.79 g"); one platform joint angle,
  70.5 deg (the seed's alpha_2; the other five angles and the base angles are not legible);
  legs are uniform cylinders with the centre of mass at their middle, spherical joints at both
  ends, prismatic joints between lower and upper legs. The seed's results this case
  reproduces: at rest the upper joints carry the platform weight / 6 = 2.9 N vertically (here
  2.911 N), and the motion repeats every 2 pi s.
  NOT reproduced: the seed's Fig. 3 shows a largest platform rotation of about 1 rad about Y;
  with the geometry chosen here it is 0.62 rad (ry between -0.619 and 0.582 rad). The seed's
  geometry is not legible enough to decide where the difference comes from. Nor (by design) the
  strong oscillation of the seed's reactions in the first second, which it puts down to its
  fixed step: from an initial state consistent at the acceleration level the reactions here
  follow the reference path from the first step.
  CHOSEN (not legible in the seed): platform joint circle radius 0.15 m; base angles -10, 10,
  110, 130, 230, 250 deg; platform angles -49.5, 49.5, 70.5, 169.5, 190.5, 289.5 deg (three-fold
  symmetric, 70.5 deg among them; which leg it belongs to is chosen); platform joint plane
  0.3565 m above the base plane; platform inertia
  of a uniform 0.15 m disc (m r^2/4, m r^2/2, m r^2/4); lower legs 0.3 kg, 15 mm radius,
  0.25 m; upper legs 0.2 kg, 10 mm radius, 0.25 m; HHT alpha -0.1 at 1 ms (the seed gives no
  step).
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
    - {type: sine, amplitude: 0.02 m, frequency: 0.15915494309 Hz}
    - {type: sine, amplitude: -0.06 m, frequency: 0.15915494309 Hz}
    - {type: sine, amplitude: 0.02 m, frequency: 0.15915494309 Hz}
    - {type: sine, amplitude: -0.02 m, frequency: 0.15915494309 Hz}
    - {type: sine, amplitude: 0.08 m, frequency: 0.15915494309 Hz}
    - {type: sine, amplitude: -0.02 m, frequency: 0.15915494309 Hz}
analyses:
  simulate:
    name: table2
    duration: 12.5 s
    output_step: 10 ms
    solver: {method: hht, alpha: -0.1, step: 1 ms}
