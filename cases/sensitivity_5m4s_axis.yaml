# Sensitivity of the tuned SICOMAT 5M4S axis: which mass and stiffness move its first mode and its
# loop margins (Sobol indices by SALib over +-20 % bounds).
name: sensitivity_5m4s_axis
description: |
  The axis of robust_5m4s_axis.yaml (the gains `mechsim tune cases/sicomat_5m4s_axis.yaml` finds)
  with the structure and load masses and the structure, sensor and load coupling stiffnesses each
  uniform within +-20 % of its value. SALib's Sobol design (Saltelli's scheme on a scrambled
  Sobol sequence, seed 1, 64 base samples: 64 x (5 + 2) = 448 points) runs the modal and
  frequency analyses at each point; SALib's analyzer gives each output's first-order and total
  indices S1, ST with 95 % bootstrap intervals. `mechsim run` runs only the modal analysis of the
  nominal axis.
  Run: mechsim sweep cases/sensitivity_5m4s_axis.yaml --workers 2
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
    sensitivity:
      method: sobol
      samples: 64
      seed: 1
      bounds:
        model.bodies[structure].mass: [2933.6 kg, 4400.4 kg]
        model.bodies[load].mass: [8.64 kg, 12.96 kg]
        model.couplings[k_structure].stiffness: [8.0e8 N/m, 1.2e9 N/m]
        model.couplings[k_sensor].stiffness: [3.04e8 N/m, 4.56e8 N/m]
        model.couplings[k_load].stiffness: [8.0e6 N/m, 1.2e7 N/m]
    analyses: [modal, frequency]
    outputs:
      f1: modal.first_flexible.frequency_hz
      pm_speed: frequency.speed.phase_margin_deg
      gm_speed: frequency.speed.gain_margin_db
      pm_position: frequency.position.phase_margin_deg
