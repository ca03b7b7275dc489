# Parameter study of the SICOMAT 5M4S axis (Gautier et al., AIM 2001): how the first flexible mode
# and the speed-loop margins move with the stiffness of the structure on the bed and the load mass.
name: sweep_5m4s_stiffness
description: |
  The axis of sicomat_5m4s_axis.yaml (same mechanics, drive and gains as given there) on a 10 x 10
  grid: the structure's mounting stiffness k_structure from 2.5e8 to 4e9 N/m (a quarter to four
  times the paper's 1e9 N/m) and the load from 2 kg to 40 kg, both log-spaced. The first flexible
  mode is the structure and the motor secondary on k_structure (the paper's f_meca near 80 Hz),
  so f1 follows sqrt(k_structure / (3667 kg + 232 kg)) / 2 pi while that mode is the lowest;
  where the structure is stiff and the load heavy, the load on k_load (1e7 N/m:
  sqrt(1e7 N/m / m_load) / 2 pi, 94 Hz at 28.7 kg) becomes the first flexible mode instead. The
  load mass also adds to the moving mass and lowers the speed-loop crossover. Each point runs the modal and frequency
  analyses; `mechsim run` runs only the modal analysis of the base case.
  Run: mechsim sweep cases/sweep_5m4s_stiffness.yaml --workers 2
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
  sweep:
    parameters:
      model.couplings[k_structure].stiffness: {range: ["2.5e8 N/m", "4e9 N/m"], count: 10, spacing: log}
      model.bodies[load].mass: {range: ["2 kg", "40 kg"], count: 10, spacing: log}
    analyses: [modal, frequency]
    outputs:
      f1: modal.first_flexible.frequency_hz
      zeta1: modal.first_flexible.damping_ratio
      pm_speed: frequency.speed.phase_margin_deg
      gm_speed: frequency.speed.gain_margin_db
      crossover_speed: frequency.speed.crossover_hz
      pm_position: frequency.position.phase_margin_deg
