"""YAML pitfalls: numbers, booleans, duplicates, alias bombs, deep nesting, merges."""

import pytest

from mechsim.case.yamlio import Map, YamlError, parse_yaml, to_python


def test_exponent_without_dot_is_a_number():
    tree = to_python(parse_yaml("a: 1e-6\nb: 2E+3\nc: -.5\nd: 3", "x.yaml"))
    assert tree == {"a": 1e-6, "b": 2000.0, "c": -0.5, "d": 3}
    assert isinstance(tree["a"], float)


def test_yes_no_on_off_stay_text():
    tree = to_python(parse_yaml("a: yes\nb: off\nc: true\nd: False\ne: NO", "x.yaml"))
    assert tree == {"a": "yes", "b": "off", "c": True, "d": False, "e": "NO"}


def test_duplicate_key_is_an_error_with_both_lines():
    with pytest.raises(YamlError) as info:
        parse_yaml("model:\n  a: 1\n  b: 2\n  a: 3\n", "x.yaml")
    (problem,) = info.value.problems
    assert (problem.line, problem.path) == (4, "model.a")
    assert "first given on line 2" in problem.message


def test_syntax_error_has_a_line():
    with pytest.raises(YamlError) as info:
        parse_yaml("a: 1\nb: [1, 2\nc: 3\n", "x.yaml")
    assert info.value.problems[0].line in (2, 3, 4)
    assert "syntax" in info.value.problems[0].message


def test_alias_bomb_is_stopped():
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    with pytest.raises(YamlError) as info:
        parse_yaml("\n".join(lines), "bomb.yaml")
    assert "alias bomb" in str(info.value)


def test_deep_nesting_is_an_error_not_a_crash():
    with pytest.raises(YamlError) as info:
        parse_yaml("a: " + "[" * 5000 + "]" * 5000, "deep.yaml")
    assert "nesting" in str(info.value)


def test_merge_keys_explicit_wins():
    text = "base: &b {stiffness: 1.0, damping: 2.0}\nc: {<<: *b, damping: 5.0}\n"
    assert to_python(parse_yaml(text, "x.yaml"))["c"] == {"stiffness": 1.0, "damping": 5.0}


def test_empty_document_is_an_empty_mapping():
    assert isinstance(parse_yaml("", "x.yaml"), Map)


def test_two_documents_are_an_error():
    with pytest.raises(YamlError):
        parse_yaml("a: 1\n---\nb: 2\n", "x.yaml")
