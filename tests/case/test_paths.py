"""Case paths (mechsim.case.paths): reading and setting values of a parsed case, validated."""

import dataclasses
import doctest

import pytest

import mechsim
from mechsim.case import case_from_text, load_case, paths
from mechsim.case.edit import relocated, set_values as edit_text
from mechsim.errors import CaseError
from tests.conftest import CASES

TEXT = """\
name: paths
model:
  type: lumped
  bodies:
    - {name: motor, inertia: 1.0e-3 kg*m^2}
    - {name: load, mass: 5 kg}
  couplings:
    - {between: [motor, load], stiffness: 1.0e4, ratio: [0.01, 1.0]}   # default name k_motor_load
    - {name: k_ground, between: [ground, load], stiffness: 10 N/m}
  friction:
    - {body: load, viscous: 3.0, coulomb: 2 N}
    - {body: motor, viscous: 1.0e-3}
  inputs:
    - {name: T, torque_on: motor}
    - {name: push, force_on: load}
  outputs:
    - {name: x, position_of: load}
analyses:
  simulate:
    - name: one
      duration: 1 s
      disturbances:
        - {input: push, signal: {type: constant, value: 4 N}}
    - {name: two, duration: 2 s}
"""


@pytest.fixture
def case():
    return case_from_text(TEXT, "paths.yaml")


def test_doctests_run():
    result = doctest.testmod(paths, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize("path, canonical, value", [
    ("model.bodies[load].mass", "model.bodies[1].mass", 5.0),
    ("model.bodies[1].mass", "model.bodies[1].mass", 5.0),
    ("model.couplings[k_motor_load].stiffness", "model.couplings[0].stiffness", 1.0e4),
    ("model.couplings[k_ground].stiffness", "model.couplings[1].stiffness", 10.0),
    ("model.couplings[0].ratio[0]", "model.couplings[0].ratio[0]", 0.01),
    ("model.friction[load].coulomb", "model.friction[0].coulomb", 2.0),
    ("model.friction[motor].viscous", "model.friction[1].viscous", 1.0e-3),
    ("analyses.simulate[one].disturbances[push].signal.value", "analyses.simulate[0].disturbances[0].signal.value", 4.0),
    ("analyses.simulate[two].duration", "analyses.simulate[1].duration", 2.0),
])
def test_resolve_by_label_or_index(case, path, canonical, value):
    where = paths.resolve(case.spec, path)
    assert where.canonical == canonical
    assert canonical in case.locations  # the loader's key: problems and edits find the line
    assert paths.get_value(case, path) == value


@pytest.mark.parametrize("path, message", [
    ("model.bodies[rotor].mass", "no item labelled 'rotor'; labels: motor, load"),
    ("model.bodies[7].mass", "has 2 item(s); [7] is beyond its end"),
    ("model.bodies.mass", "is a list: choose an item"),
    ("model.bodies[load].weight", "has no key 'weight'; keys: name, mass, inertia"),
    ("analyses.tune.method", "analyses.tune is not set in the case"),
    ("model.bodies[load].mass.value", "is a value (5.0), it has no key 'value'"),
    ("model..mass", "cannot read"),
])
def test_bad_paths_say_why(case, path, message):
    with pytest.raises(CaseError) as error:
        paths.get_value(case, path)
    assert message in str(error.value)


def test_ambiguous_label_asks_for_an_index():
    text = TEXT.replace("{body: motor, viscous: 1.0e-3}", "{body: load, viscous: 1.0e-3}")
    with pytest.raises(CaseError, match=r"has 2 items labelled 'load' \(items 0, 1\); select one by index"):
        paths.get_value(case_from_text(text), "model.friction[load].viscous")


def test_set_values_returns_a_new_validated_case(case):
    changed = paths.set_values(case, {"model.bodies[load].mass": "6.5 kg", "model.couplings[k_motor_load].stiffness": 2.0e4,
                                      "analyses.simulate[one].disturbances[push].signal.value": -1.5})
    assert paths.get_value(changed, "model.bodies[1].mass") == 6.5
    assert paths.get_value(changed, "model.couplings[0].stiffness") == 2.0e4
    assert paths.get_value(changed, "analyses.simulate[0].disturbances[0].signal.value") == -1.5
    assert paths.get_value(case, "model.bodies[1].mass") == 5.0  # the original is untouched
    assert changed.digest != case.digest and changed.locations == case.locations
    assert changed.model.bodies[0] is case.model.bodies[0]  # untouched parts are shared, not copied
    # the model built from it has the new values
    assert mechsim.build_system(changed).linear.mass[1, 1] == 6.5


@pytest.mark.parametrize("values, message", [
    ({"model.bodies[load].mass": 0.0}, ":6: model.bodies[1].mass: must be greater than 0, got 0"),
    ({"model.bodies[load].mass": "5 N"}, "model.bodies[1].mass: '5 N' has the dimension of N, expected kg"),
    ({"model.friction[load].viscous": "fast"}, "model.friction[0].viscous: cannot read 'fast' as a quantity"),
    ({"model.bodies[load].inertia": 1.0}, "model.bodies[1]: give exactly one of 'mass', 'inertia' (got 'mass' and 'inertia')"),
    ({"model.inputs[T].torque_on": "nobody"}, "model.inputs[0].torque_on"),
    ({"model.bodies[load].name": "ground"}, "'ground' is reserved"),
    ({"analyses.simulate[one].duration": -1.0}, "analyses.simulate[0].duration: must be greater than 0, got -1"),
])
def test_set_values_validates_as_the_loader_does(case, values, message):
    with pytest.raises(CaseError) as error:
        paths.set_values(case, values)
    assert message in str(error.value)


def test_set_values_reports_every_problem_at_once(case):
    with pytest.raises(CaseError) as error:
        paths.set_values(case, {"model.bodies[load].mass": -1.0, "model.friction[load].coulomb": -2.0, "nowhere": 1.0})
    assert len(error.value.problems) == 3


def test_unit_of_follows_the_model(case):
    assert paths.unit_of(case.spec, "model.bodies[load].mass") == "kg"
    assert paths.unit_of(case.spec, "model.bodies[motor].inertia") == "kg*m^2"
    assert paths.unit_of(case.spec, "model.couplings[k_ground].stiffness") == "N/m"
    assert paths.unit_of(case.spec, "model.friction[motor].viscous") == "N*m*s/rad"
    assert paths.unit_of(case.spec, "model.friction[load].coulomb") == "N"
    assert paths.unit_of(case.spec, "analyses.simulate[one].disturbances[push].signal.value") == "N"
    assert paths.unit_of(case.spec, "analyses.simulate[one].duration") == "s"


def test_walk_lists_every_value_with_its_path(case):
    found = dict(paths.walk(case.spec))
    assert found["model.bodies[1].mass"] == 5.0
    assert found["analyses.simulate[0].disturbances[0].signal.value"] == 4.0
    assert all(path in case.locations for path in found if path.startswith("model.bodies"))


def test_edit_keeps_comments_and_relocates_data_files(tmp_path):
    source = CASES / "emps_identify.yaml"
    case = load_case(source)
    text = source.read_text(encoding="utf-8")
    edited = edit_text(text, case, {"model.bodies[0].mass": 95.10409826203329, "analyses.simulate[0].disturbances[0].signal.value": 3.25},
                       digits=10)
    assert "{name: load, mass: 95.10409826}" in edited and "value: 3.25}" in edited
    assert edited.count("#") == text.count("#")  # the comments are all there
    moved = relocated(edited, case, tmp_path / "sub")
    (tmp_path / "sub").mkdir()
    written = tmp_path / "sub" / "identified.yaml"
    written.write_text(moved, encoding="utf-8")
    again = load_case(written)  # its data files are found from the new place
    assert paths.get_value(again, "model.bodies[load].mass") == 95.10409826
    assert again.resolve(again.spec.measurement.file).resolve() == (CASES / "data" / "DATA_EMPS.mat").resolve()


def test_schema_objects_stay_frozen(case):
    with pytest.raises(dataclasses.FrozenInstanceError):
        case.model.bodies[0].inertia = 2.0  # type: ignore[misc]


def test_headers_are_read_once_inside_the_block_only(tmp_path, monkeypatch):
    """mechsim identify checks a case per parameter vector inside headers_read_once: there a
    measurement file's header is read once; outside, every check reads the file as it is now
    (rewritten with another unit in its header, the next check sees it)."""
    from mechsim.case.checks import headers_read_once
    from mechsim.io import measurements

    record = tmp_path / "record.csv"
    record.write_text("t,x [m]\n0,0\n0.001,0.1\n0.002,0.2\n", encoding="utf-8")
    case = case_from_text("""\
model:
  type: lumped
  bodies: [{name: load, mass: 5 kg}]
  inputs: [{name: F, force_on: load}]
  outputs: [{name: x, position_of: load}]
analyses:
  simulate: {duration: 0.002 s}
measurement:
  file: record.csv
  signals: {x: {source: x}}
""", str(tmp_path / "case.yaml"), path=tmp_path / "case.yaml")
    reads = []
    original = measurements.read_header
    monkeypatch.setattr(measurements, "read_header", lambda *a, **k: reads.append(a[0]) or original(*a, **k))
    with headers_read_once():
        for mass in (6.0, 7.0, 8.0):
            assert paths.get_value(paths.set_values(case, {"model.bodies[load].mass": mass}), "model.bodies[0].mass") == mass
    assert len(reads) == 1
    paths.set_values(case, {"model.bodies[load].mass": 6.0})
    assert len(reads) == 2
    record.write_text("t,x [N]\n0,0\n0.001,0.1\n0.002,0.2\n", encoding="utf-8")
    with pytest.raises(CaseError, match=r"measured in N \(by the column header of record.csv\), but 'x' is simulated in m"):
        paths.set_values(case, {"model.bodies[load].mass": 7.0})
