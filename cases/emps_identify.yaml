# EMPS identification: the benchmark's IDIM-LS (Janot, Gautier, Brunot, "Data Set and Reference
# Models of EMPS", Nonlinear System Identification Benchmarks 2019, section 3) on the estimation
# record, cross-validated on the pulses record. `mechsim identify cases/emps_identify.yaml`
# estimates M, Fv, Fc and the offset; `--method output-error` refines them on the closed-loop
# simulation (DIDIM); `-o` writes this file back with the estimates.
name: emps_identify
description: |
  The EMPS test bench (see emps.yaml for the model, the controller and the data): a load on a
  ball screw in PD position control at 1 kHz. Its inverse dynamic model
  tau = M qdd + Fv qd + Fc sign(qd) + offset is linear in the unknowns; here tau = gtau*vir is the
  drive force on the input `force` and the offset is a constant force on the input `offset`
  (mechsim's offset is the paper's with the opposite sign: it acts on the load).
  The model values below are first guesses, not the paper's: they are what identification
  starts from, and what `mechsim identify -o` replaces.
  Processing as the paper's Script_IDIM_LS.m: 4th-order Butterworth at 100 Hz forward and
  backward, central differences at the 1 ms sample period (time_base: uniform; the stored t
  wanders by 2e-5 of a step), the first 49 samples dropped, decimation by 10, with MATLAB's
  filtfilt and decimate (convention: matlab: their edges, the kept samples ending on the last).
  This gives every digit the paper prints; SciPy's conventions move Fv by 0.2 %.
  The validation record is DATA_EMPS_PULSES.mat with its own simulation run (the 5 V test
  pulses injected at the controller output); the offset is one parameter tied to both runs.
model:
  type: lumped
  bodies:
    - {name: load, mass: 80 kg}
  friction:
    - {body: load, viscous: 150 N*s/m, coulomb: 15 N}
  inputs:
    - {name: force, force_on: load}
    - {name: offset, force_on: load}
  outputs:
    - {name: position, position_of: load}
    - {name: velocity, velocity_of: load}
    - {name: acceleration, acceleration_of: load}
actuator: {type: force_source, input: force, gain: 35.15065188248547, max_command: 10, command_unit: V}
control:
  type: cascade
  sample_time: 0.001 s
  position: {measured: position, gain: 160.18, resolution: 5.0e-8 m}
  speed: {from_position: fir2, structure: P, kp: 243.45}
analyses:
  simulate:
    - name: estimation
      reference: {type: table, file: data/DATA_EMPS.mat, time: t, value: qg}
      disturbances:
        - {input: offset, signal: {type: constant, value: 0 N}}
      initial:
        position: {load: 7.45e-6}      # qm[0]
        velocity: {load: 6.85e-3}      # (qm[1] - qm[0]) / 1 ms
    - name: validation
      reference: {type: table, file: data/DATA_EMPS_PULSES.mat, time: t, value: qg}
      disturbances:
        - {input: offset, signal: {type: constant, value: 0 N}}
        - {command: true, signal: {type: table, file: data/DATA_EMPS_PULSES.mat, time: t, value: pulses_N, interpolation: previous}}
      initial:
        position: {load: 7.67021588e-6}  # qm[0]
        velocity: {load: 6.874e-3}       # (qm[1] - qm[0]) / 1 ms
  identify:
    method: idim-ls
    parameters:
      - {path: "model.bodies[load].mass", bounds: [1 kg, 1000 kg]}
      - {path: "model.friction[load].viscous", bounds: [0, 2000 N*s/m]}
      - {path: "model.friction[load].coulomb", bounds: [0, 200 N]}
      - path: "analyses.simulate[estimation].disturbances[offset].signal.value"
        tied: ["analyses.simulate[validation].disturbances[offset].signal.value"]
        bounds: [-50 N, 50 N]
    processing: {filter: {order: 4, cutoff: 100 Hz}, skip_start: 49, decimate: 10, time_base: uniform, convention: matlab}
    validation:
      measurement:
        file: data/DATA_EMPS_PULSES.mat
        time: t
        run: validation
        signals:
          position: {source: qm, unit: m}
          force: {source: vir, scale: 35.15065188248547, unit: N}   # gtau [N/V] * vir [V]
measurement:
  file: data/DATA_EMPS.mat
  time: t
  run: estimation
  signals:
    position: {source: qm, unit: m}
    velocity: {source: qm, unit: m, derive: velocity, filter: {order: 4, cutoff: 100 Hz}}
    force: {source: vir, scale: 35.15065188248547, unit: N}   # gtau [N/V] * vir [V]: drive force
