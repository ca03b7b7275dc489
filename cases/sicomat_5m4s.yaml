# SICOMAT 5M4S: a high-speed machine-tool axis driven by a double linear synchronous motor.
# Gautier, Pham, Khalil, Lemoine, Poignet, "SICOMAT: a system for SImulation and COntrol
# analysis of MAchine Tools", IEEE/ASME AIM 2001, section IV and Fig. 7.
name: sicomat_5m4s
description: |
  SICOMAT 5M4S axis (Gautier et al., AIM 2001, Fig. 7): structure on the bed, linear-motor
  secondary (magnets) on the structure, primary (coil assembly) driven by the motor force
  between primary and secondary, linear-scale sensor head and load on the primary.
  Legible values from the paper: M_structure 3667 kg, m_secondary 232 kg, m_primary 92.35 kg,
  m_sensor 27.2 kg, k_structure 1e9 N/m, k_sensor 3.8e8 N/m, k_load 1e7 N/m.
  Values whose digits are damaged in the available text, read with the digits 0/1 that the
  extraction drops, and therefore CHOSEN: M_load 10.8 kg (printed ".8"), k_secondary 1e12 N/m
  (printed "e2"), viscous friction in the motor guide 88.0 N/(m/s), Coulomb friction 42 N.
  The material damping coefficients are printed as 9.5, 7.7, 4.6548 and .89 N/(m/s); taken
  literally they give damping ratios of 1e-6 to 1e-4, which no bolted machine structure has.
  They are read here as 9.5e4, 7.7e5, 4.6548e3 and 0.89e3 N/(m/s) (powers of ten lost in
  the text), which gives 2.4 %, 2.5 %, 2.3 % and 4.3 % -- a CHOSEN reading.
  The primary, sensor head and load are held only by the motor force and the guide friction,
  so the undamped model has one rigid-body mode; the first flexible mode (structure and
  secondary on the bed) is the paper's "f_meca near 80 Hz".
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
analyses:
  modal: {}
  reduce:
    - {method: balanced, order: 6}
    - {method: balanced-dc, order: 6}
    - {method: modal, fmax: 200 Hz}
    - {method: lumping, fmax: 200 Hz}
