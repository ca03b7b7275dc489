# Dietmaier's general 6-6 Stewart-Gough platform: 40 real assembly modes for one set of leg lengths
# (P. Dietmaier, "The Stewart-Gough platform of general geometry can have 40 real postures", 1998),
# as given by github.com/martyushev/fkSGP python/genSGP.py (sgpType=100).
name: stewart_dietmaier
description: |
  Dietmaier's platform for `mechsim kinematics cases/stewart_dietmaier.yaml --lengths ... --all`:
  base points, platform points (platform frame) and the leg lengths
  1.0, 0.645275, 1.086284, 1.503439, 1.281933, 0.771071 (dimensionless in the source, taken as m) are
  fkSGP's; the initial pose is fkSGP's ground-truth posture, one of the 40 (position 0.955868, -0.046996, -0.290013 m,
  fixed-axis XYZ angles from its rotation matrix).
  CHOSEN (the source is kinematics only): gravity off, platform mass 1 kg and unit inertia, legs
  0.1 kg cylinders of radius 10 mm and length 0.2 m -- they only make the model complete; the
  kinematics analysis does not use them.
model:
  type: stewart
  gravity: [0, 0, 0]
  base:
    points:
      - [0.0, 0.0, 0.0]
      - [1.107915, 0.0, 0.0]
      - [0.549094, 0.756063, 0.0]
      - [0.735077, -0.223935, 0.525991]
      - [0.514188, -0.526063, -0.368418]
      - [0.590473, 0.094733, -0.205018]
  platform:
    points:
      - [0.0, 0.0, 0.0]
      - [0.542805, 0.0, 0.0]
      - [0.956919, -0.528915, 0.0]
      - [0.665885, -0.353482, 1.402538]
      - [0.478359, 1.158742, 0.107672]
      - [-0.137087, -0.235121, 0.353913]
    mass: 1 kg
    inertia: [1, 1, 1]
    position: [0.95586803823388, -0.046995628998516, -0.290013283037649]
    orientation: [0.37544498660515285, 0.1781730959758281, 1.611908929910895]
  legs:
    lower: {mass: 0.1 kg, radius: 10 mm, length: 0.2 m}
    upper: {mass: 0.1 kg, radius: 10 mm, length: 0.2 m}
analyses:
  kinematics:
    lengths: [1.0, 0.645275, 1.086284, 1.503439, 1.281933, 0.771071]
    all: true
