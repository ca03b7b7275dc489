version: 1
name: rail_manchester_curves
description: >
  Seed 004's curving test matrix on the Manchester benchmark vehicle 1 (the vehicle, its
  parameters and what the data leave open: see rail_manchester_straight.yaml). Curve radii 500,
  1200 and 2400 m; rail inclination 1/40 and 1/20 (two contact tables of S1002 on UIC60, see the
  README in data); cant 40/1435 and 90/1435 rad; speeds 15, 30 and 45 m/s; adhesion 0.2. Each run
  goes 20 m straight, through a 50 m transition and onto the circular curve; the quasi-static
  values are the means over the last second. Y/Q below 0.8 at 45 m/s on R = 500 m is a
  plausibility check (the seed gives no numbers for it); the lateral force balance of every run is
  checked against Newton, sum Y = M (V^2/R cos c - g sin c).
model:
  type: rail_vehicle
  vehicle: manchester_vehicle1
  primary_kz: 1.22 MN/m
  contact:
    table: data/rail/s1002_uic60_140_table.csv
    length_unit: m
    reference_load: 54546.0525 N
  speed: 30 m/s
  creep_law: shen_hedrick_elkins
  friction: 0.2
analyses:
  curving:
    transition: 50 m
    straight: 20 m
    settle: 1 s
    step: 0.5 ms
    output_step: 10 ms
    runs:
      - {name: r500_i40_c40_v15, radius: 500 m, cant: 0.0278746 rad, speed: 15 m/s}
      - {name: r500_i40_c40_v30, radius: 500 m, cant: 0.0278746 rad, speed: 30 m/s}
      - {name: r500_i40_c40_v45, radius: 500 m, cant: 0.0278746 rad, speed: 45 m/s}
      - {name: r500_i40_c90_v15, radius: 500 m, cant: 0.0627178 rad, speed: 15 m/s}
      - {name: r500_i40_c90_v30, radius: 500 m, cant: 0.0627178 rad, speed: 30 m/s}
      - {name: r500_i40_c90_v45, radius: 500 m, cant: 0.0627178 rad, speed: 45 m/s}
      - {name: r1200_i40_c40_v15, radius: 1200 m, cant: 0.0278746 rad, speed: 15 m/s}
      - {name: r1200_i40_c40_v30, radius: 1200 m, cant: 0.0278746 rad, speed: 30 m/s}
      - {name: r1200_i40_c40_v45, radius: 1200 m, cant: 0.0278746 rad, speed: 45 m/s}
      - {name: r1200_i40_c90_v15, radius: 1200 m, cant: 0.0627178 rad, speed: 15 m/s}
      - {name: r1200_i40_c90_v30, radius: 1200 m, cant: 0.0627178 rad, speed: 30 m/s}
      - {name: r1200_i40_c90_v45, radius: 1200 m, cant: 0.0627178 rad, speed: 45 m/s}
      - {name: r2400_i40_c40_v15, radius: 2400 m, cant: 0.0278746 rad, speed: 15 m/s}
      - {name: r2400_i40_c40_v30, radius: 2400 m, cant: 0.0278746 rad, speed: 30 m/s}
      - {name: r2400_i40_c40_v45, radius: 2400 m, cant: 0.0278746 rad, speed: 45 m/s}
      - {name: r2400_i40_c90_v15, radius: 2400 m, cant: 0.0627178 rad, speed: 15 m/s}
      - {name: r2400_i40_c90_v30, radius: 2400 m, cant: 0.0627178 rad, speed: 30 m/s}
      - {name: r2400_i40_c90_v45, radius: 2400 m, cant: 0.0627178 rad, speed: 45 m/s}
      - {name: r500_i20_c40_v15, radius: 500 m, cant: 0.0278746 rad, speed: 15 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r500_i20_c40_v30, radius: 500 m, cant: 0.0278746 rad, speed: 30 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r500_i20_c40_v45, radius: 500 m, cant: 0.0278746 rad, speed: 45 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r500_i20_c90_v15, radius: 500 m, cant: 0.0627178 rad, speed: 15 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r500_i20_c90_v30, radius: 500 m, cant: 0.0627178 rad, speed: 30 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r500_i20_c90_v45, radius: 500 m, cant: 0.0627178 rad, speed: 45 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r1200_i20_c40_v15, radius: 1200 m, cant: 0.0278746 rad, speed: 15 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r1200_i20_c40_v30, radius: 1200 m, cant: 0.0278746 rad, speed: 30 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r1200_i20_c40_v45, radius: 1200 m, cant: 0.0278746 rad, speed: 45 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r1200_i20_c90_v15, radius: 1200 m, cant: 0.0627178 rad, speed: 15 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r1200_i20_c90_v30, radius: 1200 m, cant: 0.0627178 rad, speed: 30 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r1200_i20_c90_v45, radius: 1200 m, cant: 0.0627178 rad, speed: 45 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r2400_i20_c40_v15, radius: 2400 m, cant: 0.0278746 rad, speed: 15 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r2400_i20_c40_v30, radius: 2400 m, cant: 0.0278746 rad, speed: 30 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r2400_i20_c40_v45, radius: 2400 m, cant: 0.0278746 rad, speed: 45 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r2400_i20_c90_v15, radius: 2400 m, cant: 0.0627178 rad, speed: 15 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r2400_i20_c90_v30, radius: 2400 m, cant: 0.0627178 rad, speed: 30 m/s, table: data/rail/s1002_uic60_120_table.csv}
      - {name: r2400_i20_c90_v45, radius: 2400 m, cant: 0.0627178 rad, speed: 45 m/s, table: data/rail/s1002_uic60_120_table.csv}
