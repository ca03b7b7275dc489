"""SYNTHETIC identification experiments for the tests: a case's run is simulated by mechsim, the
chosen signals are written to a CSV measurement (with seeded Gaussian noise when asked), and an
identification case reads it back. The truth is the model the data were simulated with."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

#: a belt-driven two-mass axis (values chosen): motor and load on a belt, friction on the motor
TWO_MASS_MODEL = """
model:
  type: lumped
  bodies:
    - {name: motor, mass: 2.0 kg}
    - {name: load, mass: 5.0 kg}
  couplings:
    - {name: k_belt, between: [motor, load], stiffness: 2.0e4 N/m, damping: 15 N*s/m}
  friction:
    - {body: motor, viscous: 8 N*s/m, coulomb: COULOMB N}
  inputs:
    - {name: force, force_on: motor}
  outputs:
    - {name: x_motor, position_of: motor}
    - {name: v_motor, velocity_of: motor}
    - {name: x_load, position_of: load}
actuator: {type: force_source, input: force, gain: 1.0, time_constant: 0.5 ms, max_command: 1000}
control:
  type: cascade
  sample_time: STEP
  position: {measured: x_motor, gain: 8}
  speed: {measured: v_motor, structure: PI, kp: 200, ti: 0.15 s}
"""

TWO_MASS_TRUTH = {"model.bodies[motor].mass": 2.0, "model.bodies[load].mass": 5.0,
                  "model.couplings[k_belt].stiffness": 2.0e4, "model.couplings[k_belt].damping": 15.0,
                  "model.friction[motor].viscous": 8.0, "model.friction[motor].coulomb": 3.0}


def two_mass(coulomb: float = 3.0, step: str = "0.2 ms") -> str:
    return TWO_MASS_MODEL.replace("COULOMB", repr(coulomb)).replace("STEP", step)


def five_mass(outputs_of_every_body: bool = False, coulomb: float = 42.0, step: str = "125e-6 s") -> str:
    """The SICOMAT 5M4S axis of cases/sicomat_5m4s_axis.yaml (model, drive, controller)."""
    from tests.conftest import CASES

    text = (CASES / "sicomat_5m4s_axis.yaml").read_text(encoding="utf-8")
    model = text[text.index("model:"):text.index("analyses:")]
    model = model.replace("viscous: 88.0 N*s/m, coulomb: 42 N", f"viscous: 88.0 N*s/m, coulomb: {coulomb!r} N")
    model = model.replace("sample_time: 125e-6 s", f"sample_time: {step}")
    if outputs_of_every_body:
        model = model.replace("    - {name: sensor_velocity, velocity_of: sensor}\n",
                              "    - {name: sensor_velocity, velocity_of: sensor}\n"
                              "    - {name: structure_position, position_of: structure}\n"
                              "    - {name: secondary_position, position_of: secondary}\n"
                              "    - {name: primary_position, position_of: primary}\n")
    return "\n" + model


FIVE_MASS_TRUTH = {"model.bodies[primary].mass": 92.35, "model.bodies[load].mass": 10.8,
                   "model.couplings[k_load].stiffness": 1.0e7, "model.couplings[k_load].damping": 890.0,
                   "model.couplings[k_sensor].stiffness": 3.8e8, "model.couplings[k_sensor].damping": 4654.8,
                   "model.friction[0].viscous": 88.0}


def experiment(folder: Path, model: str, run: str, columns: dict[str, str], *, noise: dict[str, float] | None = None,
               seed: int = 0, name: str = "record.csv", output_step: float | None = None) -> Path:
    """Simulate ``run`` (YAML of one analyses.simulate run) of ``model`` and write the signals
    ``columns`` (CSV column -> simulated signal) to ``folder/name``, with Gaussian noise of
    standard deviation ``noise[column]`` [SI]."""
    import mechsim

    text = "name: synthetic_experiment\n" + textwrap.dedent(model) + "analyses:\n  simulate:\n" + textwrap.indent(
        textwrap.dedent(run).strip("\n"), "    ") + "\n"
    case = mechsim.case_from_text(text, str(folder / "experiment.yaml"), path=folder / "experiment.yaml")
    result = next(iter(mechsim.simulate(case).runs.values()))
    rng = np.random.default_rng(seed)
    time = result.time
    if output_step is not None:
        time = np.arange(0.0, result.time[-1] + 0.5 * output_step, output_step)
    data = {"t": time}
    for column, signal in columns.items():
        values = np.interp(time, result.time, result[signal])
        sigma = (noise or {}).get(column, 0.0)
        data[column] = values + sigma * rng.standard_normal(values.size) if sigma else values
    import pandas as pd

    path = folder / name
    pd.DataFrame(data).to_csv(path, index=False, float_format="%.17g")
    return path


def identification_case(folder: Path, model: str, run: str, measurement: str, identify: str, name: str = "identify.yaml"):
    """An identification case (model, the experiment's run, its measurement, analyses.identify)."""
    import mechsim

    text = ("name: synthetic_identification\ndescription: SYNTHETIC data simulated by mechsim (tests)\n"
            + textwrap.dedent(model) + "analyses:\n  simulate:\n"
            + textwrap.indent(textwrap.dedent(run).strip("\n"), "    ") + "\n  identify:\n"
            + textwrap.indent(textwrap.dedent(identify).strip("\n"), "    ") + "\nmeasurement:\n"
            + textwrap.indent(textwrap.dedent(measurement).strip("\n"), "  ") + "\n")
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return mechsim.load_case(path)


def parameters_yaml(truth: dict[str, float], factors: dict[str, float], bounds: bool = False) -> str:
    """``parameters:`` entries starting at ``factor * truth``."""
    lines = ["parameters:"]
    for path, factor in factors.items():
        start = truth[path] * factor
        extra = f", bounds: [{truth[path] * 0.2!r}, {truth[path] * 5!r}]" if bounds else ""
        lines.append(f'  - {{path: "{path}", initial: {start!r}{extra}}}')
    return "\n".join(lines)


def errors(result, truth: dict[str, float]) -> dict[str, tuple[float, float]]:
    """path -> (relative error, error in standard deviations)."""
    return {p.path: (p.value / truth[p.path] - 1.0, (p.value - truth[p.path]) / p.std) for p in result.parameters}
