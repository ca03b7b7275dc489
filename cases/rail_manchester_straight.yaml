version: 1
name: rail_manchester_straight
description: >
  Manchester benchmark vehicle 1 (a passenger coach: car body, two bogies and four wheelsets;
  Iwnicki, VSD 30, 1998) on straight track; S1002 wheels on UIC60 rails inclined 1:40, standard
  gauge. Parameters: the collected parameter file in data/rail, from two public files; they
  differ in the primary vertical stiffness (1.22 MN/m per axlebox used here, 1.20 MN/m in
  TTB-2D); heights derived from one source's expressions; the data hold no yaw dampers and no bump
  stops. The benchmark's own profiles (P8 wheel, BS113A rail) are not available. The contact table
  was computed by mechsim for S1002 on UIC60 at 1:40 at the static wheel load, 44482 kg times 9.81
  over 8 = 54546 N (see the README in data). Seed 004 reports critical speeds of 71 m/s (Simulink)
  and 73 m/s (Adams Rail) for its Manchester wagon model.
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
    nonlinear: {low: 30 m/s, high: 70 m/s, disturbance: 5 mm, duration: 5 s, step: 0.5 ms, tolerance: 0.5 m/s, speed_step: 2 m/s}
