"""One test per class of mistake: exact file, line and key in the message, exit code 2, no traceback."""

import pytest

GOOD = """\
name: chain
model:
  type: lumped
  bodies:
    - {name: m1, mass: 2.0}
    - {name: m2, mass: 1.0}
  couplings:
    - {between: [ground, m1], stiffness: 1.0e6}
    - {between: [m1, m2], stiffness: 2.0e6}
  inputs:
    - {name: F, force_on: m2}
  outputs:
    - {name: x2, position_of: m2}
analyses:
  modal: {}
"""


def _run_validate(cli, write_case, text):
    path = write_case(text)
    result = cli("validate", path)
    return path, result


def _expect(result, path, line, key, fragment):
    assert result.exit_code == 2, result.output
    expected = f"{path}:{line}: {key}: "
    lines = [l for l in result.stderr.splitlines() if l.startswith(expected)]
    assert lines, f"no line starting {expected!r} in:\n{result.stderr}"
    assert fragment in lines[0], lines[0]
    assert "Traceback" not in result.output + result.stderr


def test_good_case_is_valid(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD)
    assert result.exit_code == 0, result.stderr
    assert "ok" in result.stdout


def test_syntax_error(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("{name: m2, mass: 1.0}", "{name: m2, mass: 1.0"))
    assert result.exit_code == 2
    assert f"{path}:6: YAML syntax error" in result.stderr or f"{path}:7: YAML syntax error" in result.stderr


def test_duplicate_key(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("name: chain\n", "name: chain\nname: other\n"))
    _expect(result, path, 2, "name", "duplicate key (first given on line 1)")


def test_unknown_key_with_did_you_mean(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("stiffness: 2.0e6}", "stifness: 2.0e6}"))
    _expect(result, path, 9, "model.couplings[1].stifness", "did you mean 'stiffness'?")


def test_wrong_unit_dimension(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("mass: 2.0}", "mass: 2.0 mm}"))
    _expect(result, path, 5, "model.bodies[0].mass", "expected kg")


def test_stiffness_unit_must_match_elongation(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("stiffness: 2.0e6}", "stiffness: 2.0e6 N*m/rad}"))
    _expect(result, path, 9, "model.couplings[1].stiffness", "expected N/m (this elongation is linear)")


def test_negative_mass(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("mass: 1.0}", "mass: -1.0}"))
    _expect(result, path, 6, "model.bodies[1].mass", "must be greater than 0")


def test_missing_body_reference(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("force_on: m2", "force_on: m3"))
    _expect(result, path, 11, "model.inputs[0].force_on", "unknown body 'm3'")


def test_dangling_coupling(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("[m1, m2], stiffness", "[m1, m9], stiffness"))
    _expect(result, path, 9, "model.couplings[1].between[1]", "unknown body 'm9'")


def test_body_connected_to_nothing(cli, write_case):
    text = GOOD.replace("    - {name: m2, mass: 1.0}\n", "    - {name: m2, mass: 1.0}\n    - {name: lonely, mass: 1.0}\n")
    path, result = _run_validate(cli, write_case, text)
    _expect(result, path, 7, "model.bodies[2]", "connected to nothing")


def test_disconnected_subtree(cli, write_case):
    text = GOOD.replace(
        "    - {name: m2, mass: 1.0}\n",
        "    - {name: m2, mass: 1.0}\n    - {name: a, mass: 1.0}\n    - {name: b, mass: 1.0}\n",
    ).replace("  inputs:", "    - {between: [a, b], stiffness: 1.0e3}\n  inputs:")
    path, result = _run_validate(cli, write_case, text)
    assert result.exit_code == 2
    assert "bodies a, b form a sub-system joined neither to ground" in result.stderr


def test_missing_required_key(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("    - {name: F, force_on: m2}", "    - {force_on: m2}"))
    _expect(result, path, 11, "model.inputs[0]", "missing required key 'name'")


def test_exactly_one_of_mass_inertia(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("{name: m2, mass: 1.0}", "{name: m2, mass: 1.0, inertia: 1.0}"))
    _expect(result, path, 6, "model.bodies[1]", "give exactly one of 'mass', 'inertia'")


def test_unknown_model_type(cli, write_case):
    path, result = _run_validate(cli, write_case, GOOD.replace("type: lumped", "type: lumpd"))
    _expect(result, path, 3, "model.type", "did you mean 'lumped'?")


def test_all_problems_reported_at_once(cli, write_case):
    text = GOOD.replace("mass: 2.0}", "mass: -2.0}").replace("stiffness: 2.0e6}", "stifness: 2.0e6}").replace("force_on: m2", "force_on: m7")
    path, result = _run_validate(cli, write_case, text)
    assert result.exit_code == 2
    for key in ("model.bodies[0].mass", "model.couplings[1].stifness", "model.inputs[0].force_on"):
        assert any(l.startswith(f"{path}:") and f": {key}: " in l for l in result.stderr.splitlines()), key


def test_not_utf8(cli, tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"name: x\n\xff\xfe\x00garbage")
    result = cli("validate", path)
    assert result.exit_code == 2
    assert f"{path}:2: not UTF-8" in result.stderr


def test_missing_file(cli, tmp_path):
    result = cli("validate", tmp_path / "nope.yaml")
    assert result.exit_code == 2
    assert "file not found" in result.stderr


def test_run_with_bad_case_writes_nothing(cli, write_case, tmp_path):
    path = write_case(GOOD.replace("mass: 2.0}", "mass: two}"))
    out = tmp_path / "out"
    result = cli("run", path, "-o", out)
    assert result.exit_code == 2
    assert not out.exists()
    assert list(tmp_path.glob(".out*")) == []


@pytest.mark.parametrize("debug, shows", [(False, False), (True, True)])
def test_traceback_only_with_debug(write_case, debug, shows):
    import subprocess
    import sys

    path = write_case(GOOD.replace("mass: 2.0}", "mass: -2.0}"))
    args = [sys.executable, "-m", "mechsim"] + (["--debug"] if debug else []) + ["validate", str(path)]
    # validate reports case errors itself; modal goes through the error funnel
    args[-2] = "modal"
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 2
    assert ("Traceback" in done.stderr) is shows
    assert f"{path}:5: model.bodies[0].mass" in done.stderr
