"""The seed's Stewart platform: statics, Newton-Euler of the platform from the outputs, leg kinematics,
pose trajectories, convergence against the reference path, Exudyn, and the leg-stiffness modes."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from mechsim.models.trajectory import Constant, Sine
from mechsim.multibody import HHT, reference_simulation, simulate
from mechsim.multibody.kinematics import StewartGeometry, inverse_kinematics
from mechsim.multibody.linearize import linearize
from mechsim.multibody.rotation import matrix_from_xyz
from mechsim.multibody.stewart import LegPart, PoseMotion, StewartPlatform, circle_points, seed_platform, seed_strokes

WEIGHT = 1.79 * 9.81
UPPER = [f"upper{i}" for i in range(1, 7)]


def _at_rest(platform):
    model = platform.system(tuple(Constant(0.0) for _ in range(6))).assemble()
    return platform.signals(simulate(model, 0.01, step=1e-3, alpha=-0.1))


def test_circle_convention_up_y_matches_the_issue():
    # for up = y a point is (r cos theta, h, -r sin theta)
    points = circle_points(2.0, np.radians([0, 90, 180, 270, 30, 45]), up="y", height=0.5)
    np.testing.assert_allclose(points[:4], [[2, 0.5, 0], [0, 0.5, -2], [-2, 0.5, 0], [0, 0.5, 2]], atol=1e-15)
    np.testing.assert_allclose(circle_points(1.0, np.radians([90] * 6), up="z")[0], [0, 1, 0], atol=1e-15)


def test_statics_symmetric_platform_each_upper_joint_carries_a_sixth(platform):
    # the seed: "the Y component reaction force started at t = 0 with a value of 2.9 N ... the
    # weight of the upper platform divided by 6" (1.79 kg); up = y in the seed's frame
    r = _at_rest(platform)
    for name in UPPER:
        np.testing.assert_allclose(r[f"{name}:Fy"], WEIGHT / 6, rtol=1e-9)
    assert round(r["upper1:Fy"][0], 1) == 2.9
    # at rest every leg is in compression (tension positive)
    assert all(np.all(r[f"leg{i}:force"] < 0) for i in range(1, 7))


def test_statics_sum_of_upper_reactions_equals_weight_on_a_general_platform():
    rng = np.random.default_rng(3)
    base = circle_points(0.3, np.radians([-12, 17, 100, 141, 222, 260]), up="z") + rng.normal(0, 0.02, (6, 3))
    plat = circle_points(0.14, np.radians([-55, 41, 77, 160, 199, 290]), up="z") + rng.normal(0, 0.01, (6, 3))
    platform = StewartPlatform(StewartGeometry(base, plat), platform_mass=2.3, platform_inertia=[[0.02, 0.001, 0], [0.001, 0.03, 0.002], [0, 0.002, 0.04]],
                               position=[0.01, -0.02, 0.4], orientation=[0.05, -0.03, 0.2], gravity=(0, 0, -9.81))
    r = _at_rest(platform)
    total = sum(np.column_stack([r[f"{n}:F{a}"] for a in "xyz"]) for n in UPPER)
    np.testing.assert_allclose(total, np.broadcast_to([0, 0, 2.3 * 9.81], total.shape), rtol=0, atol=1e-9 * 2.3 * 9.81)
    # the moment balance about the centre of mass too (spherical joints: no moments)
    rot = matrix_from_xyz(platform.orientation)
    moment = sum(np.cross(rot @ plat[i], [r[f"upper{i + 1}:F{a}"][0] for a in "xyz"]) for i in range(6))
    np.testing.assert_allclose(moment, 0, atol=1e-9 * 2.3 * 9.81 * 0.3)


@pytest.fixture(scope="module")
def seed_run(platform_model, platform):
    sim = HHT(platform_model, step=1e-3, alpha=-0.1)
    sim.advance(6.5)
    # the issue's bound on the constraints at every step, on the 78-coordinate platform too
    assert sim.stats["max_constraint_residual"] <= 1e-10
    return platform.signals(sim.result())


def test_the_cases_statement_of_the_seeds_rotation_stays_true(seed_run):
    # cases/stewart_platform.yaml says the seed's "about 1 rad" about Y (Fig. 3) is NOT reproduced
    # by the chosen geometry and gives the range found; the statement must stay true
    from tests.conftest import CASES

    description = (CASES / "stewart_platform.yaml").read_text()
    assert "ry between -0.619 and 0.582 rad" in description
    np.testing.assert_allclose([seed_run["platform:ry"].min(), seed_run["platform:ry"].max()], [-0.619, 0.582], atol=5e-4)


def test_newton_euler_of_the_platform_from_the_outputs(seed_run, platform):
    # sum of the six upper reactions + weight = m a_cg; their moments = J alpha + omega x J omega,
    # all from the output signals; residual <= 1e-6 of the peak force
    r = seed_run
    m = platform.platform_mass
    inertia = np.diag(platform.platform_inertia)
    pos = np.column_stack([r[f"platform:{a}"] for a in "xyz"])
    acc = np.column_stack([r[f"platform:a{a}"] for a in "xyz"])
    omega = np.column_stack([r[f"platform:w{a}"] for a in "xyz"])
    alpha = np.column_stack([r[f"platform:dw{a}"] for a in "xyz"])
    angles = np.column_stack([r[f"platform:r{a}"] for a in "xyz"])
    forces = np.stack([np.column_stack([r[f"{n}:F{a}"] for a in "xyz"]) for n in UPPER])
    peak = np.max(np.abs(forces))
    f_res = forces.sum(axis=0) + m * np.array(platform.gravity) - m * acc
    assert np.max(np.abs(f_res)) <= 1e-6 * peak
    m_res = np.zeros_like(pos)
    for k in range(pos.shape[0]):
        rot = matrix_from_xyz(angles[k])
        jg = rot @ inertia @ rot.T
        arms = platform.geometry.platform @ rot.T
        m_res[k] = np.cross(arms, forces[:, k]).sum(axis=0) - jg @ alpha[k] - np.cross(omega[k], jg @ omega[k])
    assert np.max(np.abs(m_res)) <= 1e-6 * peak * 0.15


def test_leg_lengths_follow_the_strokes(seed_run, platform):
    lengths = platform.initial_lengths()
    for i, stroke in enumerate(seed_strokes()):
        np.testing.assert_allclose(seed_run[f"leg{i + 1}:length"], lengths[i] + stroke.sample(seed_run.time)[0], atol=1e-12)
        np.testing.assert_allclose(seed_run[f"leg{i + 1}:q"], stroke.sample(seed_run.time)[0], atol=1e-12)


def test_seed_motion_is_periodic_with_2_pi(seed_run):
    # the seed: "the harmonic response is repeated every 6.25 seconds or 2 pi"
    for name in ("platform:x", "platform:y", "platform:ry", "upper1:Fy"):
        values = seed_run[name]
        later = np.interp(seed_run.time[:200] + 2 * np.pi, seed_run.time, values)
        np.testing.assert_allclose(later, values[:200], atol=1e-6 * np.max(np.abs(values)), err_msg=name)


def test_pose_trajectory_through_inverse_kinematics(platform):
    pose = PoseMotion(y=Sine(0.02, 0.5), rx=Sine(0.05, 0.5), rz=Sine(-0.04, 0.25))
    model = platform.system(pose).assemble()
    r = simulate(model, 2.0, step=1e-3, alpha=-0.1)
    value, _, _ = pose.sample(r.time)
    np.testing.assert_allclose(r["platform:y"], platform.position[1] + value[:, 1], atol=1e-11)
    np.testing.assert_allclose(r["platform:rx"], value[:, 3], atol=1e-11)
    np.testing.assert_allclose(r["platform:rz"], value[:, 5], atol=1e-11)
    np.testing.assert_allclose(r["platform:x"], 0.0, atol=1e-11)


def test_hht_converges_at_second_order_and_meets_the_reference_path(platform_model):
    # every 10 ms from t = 0: the seed's reactions "show a very high oscillation until approximately
    # 1 second" (it blames its fixed step); from a state consistent at the acceleration level there is
    # none: HHT meets the reference path from the first step on
    reference = reference_simulation(platform_model, 1.0, t_eval=np.linspace(0, 1, 101), rtol=1e-12, atol=1e-14)
    half = np.isin(np.round(reference.time, 9), [0.5, 1.0])
    names = ("upper1:Fy", "upper4:Fx", "lower2:Fz", "leg5:drive", "platform:ax", "leg3_upper:wz")
    errors = []
    for step in (2e-2, 1e-2, 5e-3):  # above the ~1e-8 floor the Newton tolerance leaves in reactions
        r = simulate(platform_model, 1.0, step=step, alpha=-0.1)
        idx = np.searchsorted(r.time, reference.time[half] - 1e-12)
        np.testing.assert_allclose(r.time[idx], reference.time[half], atol=1e-12)
        errors.append({n: np.max(np.abs(r[n][idx] - reference[n][half])) / np.max(np.abs(reference[n])) for n in names})
    for n in names:
        ratios = [errors[0][n] / errors[1][n], errors[1][n] / errors[2][n]]
        np.testing.assert_allclose(ratios, 4.0, rtol=0.15, err_msg=f"{n}: {ratios}")
    # the benchmark's step: HHT within 1e-6 of the reference path (relative to each signal's peak)
    r = simulate(platform_model, 1.0, step=1e-3, alpha=-0.1)
    idx = np.searchsorted(r.time, reference.time - 1e-12)
    for n in ("upper1:Fy", "upper4:Fx", "upper6:Fz", "lower2:Fz", "leg5:drive", "leg2:drive", "leg3_upper:wz",
              "platform:vx", "platform:wz", "leg1_lower:x"):
        assert np.max(np.abs(r[n][idx] - reference[n])) <= 1e-6 * np.max(np.abs(reference[n])), n
    # accelerations carry the Newton tolerance over beta h^2: 1.5e-6 here
    assert np.max(np.abs(r["platform:ax"][idx] - reference["platform:ax"])) <= 5e-6 * np.max(np.abs(reference["platform:ax"]))


def test_same_platform_in_exudyn(platform):
    pytest.importorskip("exudyn", reason="exudyn (the test extra) is not installed: no independent-engine check")
    from . import exudyn_stewart

    amplitudes = (0.02, -0.06, 0.02, -0.02, 0.08, -0.02)
    et, eout = exudyn_stewart.run(platform, amplitudes, step=1e-3, end_time=2.0, spectral_radius=0.9 / 1.1)
    r = platform.signals(simulate(platform.system(seed_strokes()).assemble(), 2.0, step=1e-3, alpha=-0.1))
    np.testing.assert_allclose(et, r.time, atol=1e-12)
    pos = np.column_stack([r[f"platform:{a}"] for a in "xyz"])
    np.testing.assert_allclose(eout["platform:position"], pos, rtol=0, atol=1e-4 * np.max(np.abs(pos)))
    rot = np.array([matrix_from_xyz(a) for a in np.column_stack([r[f"platform:r{a}"] for a in "xyz"])])
    np.testing.assert_allclose(eout["platform:rotation"].reshape(-1, 3, 3), rot, atol=1e-4)
    for joint in ("upper1", "upper4", "lower2", "lower6"):
        mine = np.column_stack([r[f"{joint}:F{a}"] for a in "xyz"])
        # Exudyn's spherical-joint force acts on its first body: the opposite of mechsim's
        np.testing.assert_allclose(-eout[joint], mine, rtol=0, atol=1e-4 * np.max(np.abs(mine)), err_msg=joint)
    for leg in (1, 5):
        # Exudyn's distance constraint force is positive in tension, as mechsim's leg force
        np.testing.assert_allclose(eout[f"leg{leg}:drive"][:, 0], r[f"leg{leg}:force"], rtol=0,
                                   atol=1e-4 * np.max(np.abs(r[f"leg{leg}:force"])))


def test_universal_base_joints_lock_the_leg_spin_and_keep_the_platform_motion(platform, seed_run):
    universal = seed_platform(base_joint="universal")
    model = universal.system(seed_strokes()).assemble()
    r = universal.signals(simulate(model, 1.0, step=1e-3, alpha=-0.1))
    n = r.time.size
    np.testing.assert_allclose(r["platform:x"], seed_run["platform:x"][:n], atol=1e-12)
    # a spherical joint has no moment; a universal joint has one about its locked axis
    assert np.max(np.abs(seed_run["lower1:Mx"][:n])) < 1e-12
    # the universal joint's moment has no component along either cross axis: axis1 (fixed in the
    # ground) and axis2 (fixed in the leg: the joint frame's u axis, which is fixed in body 2)
    joint = next(j for j in model.system.joints if j.name == "lower1")
    moment = np.column_stack([r[f"lower1:M{a}"] for a in "xyz"])
    assert np.max(np.abs(moment @ np.array(joint.axis1))) < 1e-9
    assert np.max(np.abs(r["lower1:Mu"])) < 1e-9
    assert np.max(np.abs(moment)) > 1e-8  # it does carry a moment (about its locked spin axis)


def test_leg_stiffness_modes_equal_the_jacobian_formula():
    # massless legs (1e-6 kg), compliant legs k, no gravity, universal base joints (no leg spin):
    # the six modes are those of J^T K J against the platform mass matrix
    k = 2.0e6
    platform = seed_platform(lower=LegPart(1e-6, 0.015, 0.25), upper=LegPart(1e-6, 0.01, 0.25),
                             base_joint="universal", leg_stiffness=k, gravity=(0, 0, 0))
    model = platform.system().assemble()
    lin = linearize(model, independent=[f"platform:{a}" for a in ("x", "y", "z", "phix", "phiy", "phiz")])
    jac = inverse_kinematics(platform.geometry, platform.position, platform.orientation).jacobian
    mass = scipy.linalg.block_diag(platform.platform_mass * np.eye(3), np.diag(platform.platform_inertia))
    expected = np.sqrt(scipy.linalg.eigvalsh(jac.T @ (k * np.eye(6)) @ jac, mass)) / (2 * np.pi)
    np.testing.assert_allclose(lin.frequencies_hz(), np.sort(expected), rtol=1e-5)
    from mechsim.analysis.modal import modal_analysis

    np.testing.assert_allclose(modal_analysis(lin.model).frequencies_hz, np.sort(expected), rtol=1e-5)


def test_actuator_inputs_reproduce_the_prescribed_leg_forces(platform):
    # drive the legs by external forces equal to the driving forces of the prescribed motion
    # (sampled at 1 kHz, held): the platform follows the prescribed motion closely
    driven = platform.system(seed_strokes()).assemble()
    sim_d = HHT(driven, step=1e-3, alpha=-0.1)
    free = seed_platform(actuators=True)
    model = free.system().assemble()
    # start the force-driven platform on the same consistent state (velocities of the strokes)
    sim_f = HHT(model, step=1e-3, alpha=-0.1, state=_state_with_velocity(model, driven))
    for k in range(1, 301):
        forces = -np.array([_drive_force(sim_d, driven, i) for i in range(1, 7)])
        sim_f.set_inputs({f"leg{i}_actuator": -forces[i - 1] for i in range(1, 7)})
        sim_d.advance(k * 1e-3)
        sim_f.advance(k * 1e-3)
    rd, rf = sim_d.result(), sim_f.result()
    # held forces: a first-order hold error; after 0.3 s the platform is within 0.1 mm
    assert np.max(np.abs(rf["platform:y"] - rd["platform:y"])) < 1e-4
    assert sim_f.stats["restarts"] == 300


def _drive_force(sim, model, leg):
    state = sim.state
    row = model.driver_rows[f"leg{leg}"][0]
    return -state.lam[row]


def _state_with_velocity(model, driven):
    from mechsim.multibody.system import State

    q = driven.initial.q.copy()
    v = driven.initial.v.copy()
    a, lam = model.solve_accelerations(q, v, 0.0, np.zeros(len(model.input_names)))
    return State(0.0, q, v, a, lam)


def _against_exudyn(platform, offsets, step, end_time):
    """Largest differences mechsim - Exudyn, relative to each signal's peak, of the compliant platform."""
    from . import exudyn_stewart

    et, eout = exudyn_stewart.run(platform, offsets, step=step, end_time=end_time, spectral_radius=0.9 / 1.1)
    r = platform.signals(simulate(platform.system(tuple(Constant(c) for c in offsets)).assemble(), end_time, step=step,
                                  alpha=-0.1))
    np.testing.assert_allclose(et, r.time, atol=1e-12)
    pos = np.column_stack([r[f"platform:{a}"] for a in "xyz"])
    rot = np.array([matrix_from_xyz(a) for a in np.column_stack([r[f"platform:r{a}"] for a in "xyz"])])
    omega = np.column_stack([r[f"platform:w{a}"] for a in "xyz"])
    out = {"position": np.max(np.abs(eout["platform:position"] - pos)) / np.max(np.abs(pos - pos[0])),
           "rotation": np.max(np.abs(eout["platform:rotation"].reshape(-1, 3, 3) - rot)) / np.max(np.abs(rot - rot[0])),
           "angular velocity": np.max(np.abs(eout["platform:angular_velocity"] - omega)) / np.max(np.abs(omega))}
    for joint in ("upper1", "upper4", "lower2", "lower6"):
        mine = np.column_stack([r[f"{joint}:F{a}"] for a in "xyz"])
        out[joint] = np.max(np.abs(-eout[joint] - mine)) / np.max(np.abs(mine))  # Exudyn's acts on the first body
    tops = pos[:, None, :] + np.einsum("kij,lj->kli", rot, platform.geometry.platform)
    for leg in (1, 5):
        axis = tops[:, leg - 1] - platform.geometry.base[leg - 1]
        axis /= np.linalg.norm(axis, axis=1)[:, None]
        # Exudyn's spring-damper force vector along the leg: tension positive, as mechsim's leg force
        theirs = np.einsum("ki,ki->k", eout[f"leg{leg}:drive"], axis)
        out[f"leg{leg}:force"] = np.max(np.abs(theirs - r[f"leg{leg}:force"])) / np.max(np.abs(r[f"leg{leg}:force"]))
    return out


@pytest.mark.slow
def test_compliant_platform_in_motion_matches_exudyn():
    # a dynamic trajectory (the prescribed-stroke platform's pose is kinematics alone): compliant
    # legs (2e4 N/m, 20 N s/m) pull towards stroke offsets of a tenth of Table 2's amplitudes; the
    # platform swings to that pose through 3-D vibrations (tilts of 0.1 rad, modes of 20..70 Hz).
    # Exudyn (generalized-alpha) and mechsim (HHT) are different second-order methods: their
    # difference falls 4x per halved step; at 0.125 ms it is within 1e-4 of each signal's peak
    pytest.importorskip("exudyn", reason="exudyn (the test extra) is not installed: no independent-engine check")
    platform = seed_platform(leg_stiffness=2.0e4, leg_damping=20.0)
    offsets = tuple(0.1 * a for a in (0.02, -0.06, 0.02, -0.02, 0.08, -0.02))
    coarse = _against_exudyn(platform, offsets, 2.5e-4, 0.3)
    fine = _against_exudyn(platform, offsets, 1.25e-4, 0.3)
    for name, value in fine.items():
        assert value <= 1e-4, f"{name}: {value:.2e} of its peak"
        assert coarse[name] / value >= 3.0, f"{name}: {coarse[name]:.2e} -> {value:.2e} (second order: 4)"
