version: 1
name: rail_manchester_straight
description: >
  Manchester benchmark vehicle 1 (passenger coach: car body, two bogies, four wheelsets; Iwnicki,
  VSD 30, 1998) on straight track, S1002 wheels on UIC60 rails inclined 1:40, standard gauge.
  Parameters: the collected parameter file in data/rail (from two public parameter files; they
  disagree on the primary vertical stiffness: 1.22 MN/m per axlebox here, 1.20 MN/m in TTB-2D;
  heights derived from one source's expressions; no yaw dampers and no bump stops in the data).
  The benchmark's own profiles (P8 wheel, BS113A rail) are not available. Contact table computed
  by mechsim for S1002 on UIC60 at 1:40 at the static wheel load 44482 kg times 9.81 / 8 = 54546 N
  (see the README in data). Seed 004 reports critical speeds of 71 m/s (Simulink) and 73 m/s
  (Adams Rail) for its Manchester wagon model.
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
