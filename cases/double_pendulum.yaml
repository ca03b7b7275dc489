# A double pendulum as a 3-D multibody model: the issue's example, and the validation case of
# Project Chrono's HHT integrator (Negrut, Rampalli, Ottarsson, Sajdak 2007).
name: double_pendulum
description: |
  Two unit links (m = 1 kg, l = 1 m, inertia 1 kg*m^2 about each axis through the centre of
  mass) on revolute joints about z at (0, 0, 0) and (1, 0, 0), released at rest from the
  horizontal under g = 10 m/s^2 along -y: the values of Chrono's HHT validation notes. HHT with
  alpha = 0 (no numerical damping) at 0.2 ms, as the issue's example; 1 s.
model:
  type: multibody
  gravity: [0, -10, 0]
  bodies:                              # position/orientation: centre of mass at t = 0, fixed-axis XYZ angles
    - {name: link1, mass: 1 kg, inertia: [1, 1, 1], position: [0.5, 0, 0]}
    - {name: link2, mass: 1 kg, inertia: [1, 1, 1], position: [1.5, 0, 0]}
  joints:                              # point and axis in global coordinates at t = 0
    - {name: shoulder, type: revolute, between: [ground, link1], at: [0, 0, 0], axis: [0, 0, 1]}
    - {name: elbow, type: revolute, between: [link1, link2], at: [1, 0, 0], axis: [0, 0, 1]}
analyses:
  simulate: {duration: 1 s, solver: {method: hht, alpha: 0, step: 0.2 ms}, output_step: 1 ms}
