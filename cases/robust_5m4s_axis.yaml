# Robustness of the tuned SICOMAT 5M4S axis: every mass and stiffness within +-10 %, 500 random
# points; the spread of the loop margins and of the step overshoot.
name: robust_5m4s_axis
description: |
  The axis of sicomat_5m4s_axis.yaml with the gains `mechsim tune cases/sicomat_5m4s_axis.yaml`
  finds (frequency approach: speed crossover 2 pi f1 / 4 with 45 deg phase margin, position gain
  at 2 pi f1 / 16): kp 102.232 A/(m/s), ti 8.68353 ms, position gain 28.9453 1/s. Each of the
  five masses and four coupling stiffnesses is drawn uniformly within +-10 % of its value
  (independently; seed 1), the damping coefficients are kept. Each point runs the modal and
  frequency analyses: the first flexible mode, the speed and position loops' margins and the
  speed loop's closed-loop step overshoot (linear model, python-control step_info semantics; the
  position loop's step has no overshoot to speak of, 1e-10 %, so it is not collected).
  `mechsim run` runs only the modal analysis of the nominal axis.
  Run: mechsim sweep cases/robust_5m4s_axis.yaml --workers 2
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
  position: {measured: sensor_position, gain: 28.9453, resolution: 1.0e-7 m}
  speed: {measured: sensor_velocity, structure: PI, kp: 102.232, ti: 0.00868353 s}
analyses:
  modal: {}
  sweep:
    monte_carlo:
      samples: 500
      seed: 1
      distributions:
        model.bodies[structure].mass: {uniform: [0.9, 1.1], relative: true}
        model.bodies[secondary].mass: {uniform: [0.9, 1.1], relative: true}
        model.bodies[primary].mass: {uniform: [0.9, 1.1], relative: true}
        model.bodies[sensor].mass: {uniform: [0.9, 1.1], relative: true}
        model.bodies[load].mass: {uniform: [0.9, 1.1], relative: true}
        model.couplings[k_structure].stiffness: {uniform: [0.9, 1.1], relative: true}
        model.couplings[k_secondary].stiffness: {uniform: [0.9, 1.1], relative: true}
        model.couplings[k_sensor].stiffness: {uniform: [0.9, 1.1], relative: true}
        model.couplings[k_load].stiffness: {uniform: [0.9, 1.1], relative: true}
    analyses: [modal, frequency]
    outputs:
      f1: modal.first_flexible.frequency_hz
      pm_speed: frequency.speed.phase_margin_deg
      gm_speed: frequency.speed.gain_margin_db
      pm_position: frequency.position.phase_margin_deg
      gm_position: frequency.position.gain_margin_db
      overshoot_speed: frequency.speed.step.overshoot_percent
