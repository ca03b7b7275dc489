version: 1
name: sweep_rail_conicity
description: >
  Where the linear critical speed of the Manchester benchmark vehicle 1 (as in
  rail_manchester_straight.yaml) falls as the equivalent conicity grows, as it does when the wheel
  treads wear hollow: the vehicle linearised with an equivalent cone of conicity 0.05 to 0.40
  (8 log-spaced values) instead of the contact table's, and at each point the eigenvalues over
  10-150 m/s, the linear critical speed (least-damped mode's damping crossing zero) and the
  hunting frequency. The critical speed falls as the conicity grows (for a single suspended
  wheelset as 1/sqrt(conicity), Wickens);
  the seed reports 71-73 m/s for its wagon. `mechsim run` runs the base case's linear analysis.
  Run: mechsim sweep cases/sweep_rail_conicity.yaml --workers 2
model:
  type: rail_vehicle
  vehicle: manchester_vehicle1
  primary_kz: 1.22 MN/m
  contact:
    table: data/rail/s1002_uic60_140_table.csv
    length_unit: m
    reference_load: 54546.0525 N
  speed: 60 m/s
  creep_law: shen_hedrick_elkins
  friction: 0.3
analyses:
  critical_speed:
    speeds: [10 m/s, 150 m/s]
    points: 57
    amplitude: 3 mm
    conicity: 0.2
  sweep:
    parameters:
      analyses.critical_speed.conicity: {range: [0.05, 0.4], count: 8, spacing: log}
    analyses: [critical_speed]
    outputs:
      v_crit: critical_speed.linear.critical_speed
      f_hunt: critical_speed.linear.hunting_frequency
