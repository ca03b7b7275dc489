"""Stewart-platform kinematics: inverse, Jacobian, forward round trips, singularity, all real solutions."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from mechsim.multibody.kinematics import (
    SingularConfigurationWarning, StewartGeometry, all_forward_solutions, forward_kinematics, inverse_kinematics,
)
from mechsim.multibody.rotation import matrix_from_xyz, rotation_vector_matrix
from mechsim.multibody.stewart import circle_points, seed_platform

DATA = Path(__file__).resolve().parent.parent / "data" / "stewart"


def _seed_geometry():
    return seed_platform().geometry


def test_inverse_kinematics_of_the_level_home_pose():
    # symmetric platform at its home pose: all six legs equally long, by symmetry
    platform = seed_platform()
    ik = inverse_kinematics(platform.geometry, platform.position, platform.orientation)
    np.testing.assert_allclose(ik.lengths, ik.lengths[0], rtol=1e-14)
    expected = np.linalg.norm(platform.platform_points()[0] - platform.geometry.base[0])
    np.testing.assert_allclose(ik.lengths[0], expected, rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(ik.unit_vectors, axis=1), 1.0, rtol=1e-14)
    assert 1 < ik.condition < 100 and not ik.singular


def test_leg_jacobian_against_finite_differences():
    geo = _seed_geometry()
    rng = np.random.default_rng(1)
    r0 = np.array([0.01, 0.35, -0.02])
    a0 = matrix_from_xyz([0.1, -0.2, 0.05])
    ik = inverse_kinematics(geo, r0, a0)
    eps = 1e-6
    for _ in range(3):
        twist = rng.normal(size=6)
        plus = inverse_kinematics(geo, r0 + eps * twist[:3], rotation_vector_matrix(eps * twist[3:]) @ a0).lengths
        minus = inverse_kinematics(geo, r0 - eps * twist[:3], rotation_vector_matrix(-eps * twist[3:]) @ a0).lengths
        np.testing.assert_allclose(ik.jacobian @ twist, (plus - minus) / (2 * eps), rtol=1e-7, atol=1e-10)


def test_forward_inverse_round_trips_on_random_poses():
    geo = _seed_geometry()
    rng = np.random.default_rng(7)
    home_r, home_a = np.array([0, 0.3565, 0]), np.eye(3)
    for _ in range(20):
        r = home_r + rng.uniform(-0.03, 0.03, 3)
        angles = rng.uniform(-0.2, 0.2, 3)
        lengths = inverse_kinematics(geo, r, angles).lengths
        fk = forward_kinematics(geo, lengths, home_r, home_a)
        assert fk.converged and fk.residual <= 1e-12 and fk.iterations > 0
        np.testing.assert_allclose(fk.position, r, atol=1e-10)
        np.testing.assert_allclose(fk.orientation, angles, atol=1e-10)
        np.testing.assert_allclose(inverse_kinematics(geo, fk.position, fk.rotation).lengths, lengths, atol=1e-12)


def test_forward_kinematics_reports_unreachable_lengths():
    geo = _seed_geometry()
    fk = forward_kinematics(geo, [2.0, 0.1, 2.0, 0.1, 2.0, 0.1], [0, 0.3565, 0], np.eye(3), max_iterations=50)
    assert not fk.converged and fk.residual > 1e-3


def test_singular_pose_is_warned():
    # base and platform the same hexagon, legs parallel: rotation about the vertical is free
    ring = circle_points(0.2, np.radians([0, 60, 120, 180, 240, 300]), up="z")
    geo = StewartGeometry(ring, ring)
    with pytest.warns(SingularConfigurationWarning, match="near a singularity"):
        ik = inverse_kinematics(geo, [0, 0, 0.5], [0, 0, 0])
    assert ik.singular and ik.condition > 1e10
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        platform = seed_platform()
        assert not inverse_kinematics(platform.geometry, platform.position, [0, 0, 0.3]).singular


def test_dietmaier_platform_has_forty_real_solutions():
    # Dietmaier's general 6-6 platform with 40 real postures (fkSGP's list, precision ~1e-5,
    # tests/data/stewart/dietmaier_40real_fkSGP.json): every one found, polished to <= 1e-10 m
    data = json.loads((DATA / "dietmaier_40real_fkSGP.json").read_text())
    geo = StewartGeometry(np.array(data["X_base"]), np.array(data["x_platform"]))
    result = all_forward_solutions(geo, data["leg_lengths"])
    assert result.complete and result.complex_solutions == 40 and result.failed_paths == 0
    assert len(result.solutions) == 40
    for solution in result.solutions:
        assert solution.residual <= 1e-10
        # (some of the 40 poses are close to singular: no warning wanted here)
        lengths = inverse_kinematics(geo, solution.position, solution.rotation, singular_threshold=np.inf).lengths
        np.testing.assert_allclose(lengths, data["leg_lengths"], atol=1e-10)
    matched = set()
    for ref in data["all_real_solutions_computed_with_fkSGP_solver66"]:
        distance = [np.linalg.norm(s.rotation - np.array(ref["R"])) + np.linalg.norm(s.position - np.array(ref["t"]))
                    for s in result.solutions]
        k = int(np.argmin(distance))
        assert distance[k] < 1e-4
        matched.add(k)
    assert len(matched) == 40
    truth = data["ground_truth_one_of_40"]
    assert min(np.linalg.norm(s.rotation - np.array(truth["R"])) + np.linalg.norm(s.position - np.array(truth["t"]))
               for s in result.solutions) < 1e-6


def test_random_platform_ground_truth_is_among_the_solutions():
    # fkSGP's synthetic test (python/test2_fkSGP.py): random geometry, random pose R = Cayley(p),
    # leg lengths from it; the true pose must be among the real solutions
    rng = np.random.default_rng(11)
    base, plat = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    p = rng.normal(size=3)
    skew = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    rot = np.linalg.solve(np.eye(3) - skew, np.eye(3) + skew)
    t = rng.normal(size=3)
    geo = StewartGeometry(base, plat)
    lengths = inverse_kinematics(geo, t, rot, singular_threshold=np.inf).lengths
    result = all_forward_solutions(geo, lengths, seed=2)
    assert result.complete
    assert min(np.linalg.norm(s.rotation - rot) + np.linalg.norm(s.position - t) for s in result.solutions) < 1e-8
    assert len(result.solutions) % 2 == 0  # complex solutions come in conjugate pairs: 40 - even = even
