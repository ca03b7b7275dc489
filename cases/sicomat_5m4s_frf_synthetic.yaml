# SYNTHETIC DATA. The SICOMAT 5M4S axis: drive-train parameters fitted to a frequency response.
# The "measurements" are mechsim's own simulation of this case with seeded noise, written by
# data/make_5m4s_chirp_synthetic.py: a check that `mechsim identify` recovers the values the data
# were made with, not a measurement of a machine.
name: sicomat_5m4s_frf_synthetic
description: |
  SYNTHETIC. The mechanics and drive of sicomat_5m4s_axis.yaml (Gautier et al., SICOMAT, AIM
  2001; see that file for the damaged digits and how they were read), with the Coulomb friction
  of the motor guide left out: the FRF model is linear, and Coulomb friction would show in the
  response as an amplitude-dependent damping.
  The cascade runs at 64 kHz here instead of the axis' 8 kHz: the logged force of a drive whose
  current loop lags its zero-order-hold command is not the band-limited force the continuous
  model takes, and the sampled response differs from the continuous one by a phase lead of
  about h^2/(12 T) (h the sample period, T the current-loop time constant) and a magnitude loss
  growing with f^2. Measured here against the exact sampled-data response at 677 Hz: 6.5 us and
  2.3 % at 8 kHz, 0.10 us and 0.06 % at 64 kHz -- at 8 kHz too much for the 1 % this synthetic
  case checks. Measured FRFs of real drives carry the same effect: fit them well below the
  sample rate.
  Experiment: the cascade holds the position at 0 while a periodic linear chirp (10 Hz to
  1.5 kHz in 1 s, five periods, 5 A in the estimation record, 8 A in the validation record) is
  added to the current set-point. Logged at 4 kHz: the motor force (force constant times the
  measured current) with noise of 0.1 % of its RMS, and the scale head's velocity with noise of
  3 % of its RMS (seeded Gaussian noise, seeds 15 and 16). H1 = S_uy/S_uu is unbiased for noise
  on the output; the small input noise biases it low by S_nn/S_uu, about 1e-6 here.
  Truth: the model values below. The unknowns start 15-30 % away from them. The sensor head's
  mass is not one of them: measured at the head itself, the response gives the head's mode
  (frequency, damping) and the total mass, not its mass and stiffness apart (k_s/(m_p m_s) is
  fixed by those two). The fit uses whole periods (a boxcar window one period long, the first
  period dropped), so it is free of leakage.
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
    - {between: [secondary, primary], viscous: 88.0 N*s/m}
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
  sample_time: 15.625e-6 s
  delay: 1
  position: {measured: sensor_position, gain: 33.5, resolution: 1.0e-7 m}
  speed: {measured: sensor_velocity, structure: PI, kp: 138, ti: 0.0079 s}
analyses:
  simulate:
    - name: estimation
      duration: 5 s
      output_step: 0.25 ms
      reference: {type: constant, value: 0 m}
      disturbances:
        - {command: true, signal: {type: chirp, amplitude: 5, f0: 10 Hz, f1: 1500 Hz, duration: 1 s, periods: 5}}   # A
    - name: validation
      duration: 5 s
      output_step: 0.25 ms
      reference: {type: constant, value: 0 m}
      disturbances:
        - {command: true, signal: {type: chirp, amplitude: 8, f0: 10 Hz, f1: 1500 Hz, duration: 1 s, periods: 5}}   # A
  identify:
    method: frf
    frf: {input: motor_force, output: sensor_velocity, segment: 1 s, overlap: 0, window: boxcar, skip: 1 s,
          band: [20 Hz, 1000 Hz], min_coherence: 0.5}
    parameters:
      - {path: "model.bodies[primary].mass", initial: 110 kg}
      - {path: "model.bodies[load].mass", initial: 13 kg}
      - {path: "model.couplings[k_load].stiffness", initial: 1.3e7 N/m}
      - {path: "model.couplings[k_load].damping", initial: 0.7e3 N*s/m}
      - {path: "model.couplings[k_sensor].stiffness", initial: 3.0e8 N/m}
      - {path: "model.couplings[k_sensor].damping", initial: 6.0e3 N*s/m}
    validation:
      measurement:
        file: data/sicomat_5m4s_chirp_synthetic_validation.npz
        run: validation
        signals:
          motor_force: {source: force, unit: N}
          sensor_velocity: {source: velocity, unit: m/s}
measurement:
  file: data/sicomat_5m4s_chirp_synthetic.npz
  run: estimation
  signals:
    motor_force: {source: force, unit: N}
    sensor_velocity: {source: velocity, unit: m/s}
