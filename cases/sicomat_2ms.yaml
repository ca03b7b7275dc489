# SICOMAT 2MS example: motor, belt between two pulleys, gearwheel (pinion) on a rack, load.
# Gautier et al., AIM 2001, section II.C, Fig. 3 and eqs. (3)-(9).
name: sicomat_2ms
description: |
  The 2MS (two masses, one stiffness) example of SICOMAT (Gautier et al., AIM 2001, Fig. 3):
  motor rotor and shaft, driving pulley, belt, driven pulley, gearwheel (pinion) on a rack
  carrying the load. Every element is written as it is built; mechsim merges the rigid
  transmissions itself, so J_eq = J_m + J_am + J_pm + m_c*R_pm^2 (eq. 7) and
  M_2eq = M_cre + M_load + (J_pig + J_apig + J_pc)/R_pig^2 (eq. 6) are not typed in anywhere.
  The global torsion stiffness k_eq and damping mu_eq act between the belt-driven pulley
  (theta_m / n_b, n_b = R_pc / R_pm) and the gearwheel (x_M / R_pig), as in eqs. (8)-(9).
  The paper gives no numbers for this example: every value below is CHOSEN to be typical of a
  small belt-and-rack axis (1 kW servo motor, belt ratio 2, 40 mm pinion, 150 kg load).
model:
  type: lumped
  bodies:
    - {name: rotor, inertia: 1.2e-3 kg*m^2}          # J_m
    - {name: motor_shaft, inertia: 1.0e-4 kg*m^2}    # J_am
    - {name: motor_pulley, inertia: 2.0e-4 kg*m^2}   # J_pm, radius R_pm = 30 mm
    - {name: belt, mass: 0.5 kg}                     # m_c
    - {name: driven_pulley, inertia: 8.0e-4 kg*m^2}  # J_pc, radius R_pc = 60 mm
    - {name: pinion_shaft, inertia: 1.0e-4 kg*m^2}   # J_apig
    - {name: pinion, inertia: 5.0e-4 kg*m^2}         # J_pig, radius R_pig = 40 mm
    - {name: rack, mass: 8.0 kg}                     # M_cre
    - {name: load, mass: 150 kg}                     # M_load
  transmissions:
    - {driver: rotor, driven: motor_shaft, gear_ratio: 1}
    - {driver: rotor, driven: motor_pulley, gear_ratio: 1}
    - {driver: motor_pulley, driven: belt, radius: 30 mm}        # x_pm = R_pm * theta_m (eq. 1)
    - {driver: load, driven: rack, factor: 1}
    - {driver: rack, driven: pinion, radius: 40 mm}              # x_M = R_pig * theta_pig
    - {driver: pinion, driven: pinion_shaft, gear_ratio: 1}
    - {driver: pinion, driven: driven_pulley, gear_ratio: 1}
  couplings:
    # k_eq between the belt-driven pulley (theta_m/n_b) and the gearwheel: ratio [1/n_b, 1]
    - {name: k_eq, between: [rotor, pinion], ratio: [0.5, 1.0], kind: torsional,
       stiffness: 1.5e3 N*m/rad, damping: 0.3 N*m*s/rad}
  friction:
    - {body: rotor, viscous: 2.0e-3 N*m*s/rad, coulomb: 0.05 N*m}   # motor bearings
    - {body: load, viscous: 150 N*s/m, coulomb: 30 N}               # load guides (f_eq)
  inputs:
    - {name: motor_torque, torque_on: rotor}
  outputs:
    - {name: motor_angle, position_of: rotor}
    - {name: motor_speed, velocity_of: rotor}
    - {name: load_position, position_of: load}
    - {name: load_velocity, velocity_of: load}
analyses:
  modal: {}
