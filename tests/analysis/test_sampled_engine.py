"""The sampled-data engine's tables and bookkeeping, each against an independent computation:
hold maps against scipy's matrix exponential, guard rows against the kernel's own element tests,
chunked and resumed runs against one uninterrupted run."""

import numpy as np
import pytest
import scipy.linalg

from mechsim.analysis import _kernel, _tables
from mechsim.analysis._discrete import element_arrays, kernel_rows, mode_tables, padded_rows, padded_width
from mechsim.errors import ModelError
from mechsim.analysis.simulate import simulate
from mechsim.case import load_case
from mechsim.models import trajectory
from mechsim.models.trajectory import end_time
from mechsim.pipeline import build, simulation_setup
from tests.conftest import CASES


def case_setup(stem):
    case = load_case(CASES / f"{stem}.yaml")
    runs = case.analyses.simulate
    run = runs[0] if isinstance(runs, tuple) else runs
    return simulation_setup(case, build(case), run), run


@pytest.mark.parametrize("stem", ["sicomat_5m4s_axis", "aew_radar_scanner", "emps"])
def test_hold_maps_match_scipy_expm(stem):
    """Every mode and level: [Phi, Gamma, gamma] = expm([[A, B, e], [0, 0, 0]] tau), to 1e-12 of
    the largest entry (each level from a direct exponential squared up at most 9 times)."""
    (plant, controller, *_), _ = case_setup(stem)
    h = controller.base_period
    levels = 20
    tables, _ = mode_tables(plant, h, levels)
    n, n_w = plant.order, plant.b.shape[1]
    for vector in plant.all_modes():
        m = plant.mode_index(vector)
        a, b, e = plant.affine(vector)
        aug = np.zeros((n + n_w + 1, n + n_w + 1))
        aug[:n, :n], aug[:n, n: n + n_w], aug[:n, -1] = a, b, e
        for level in range(levels + 1):
            reference = scipy.linalg.expm(aug * h / 2.0 ** (levels - level))
            for got, want in ((tables.phi[m, level], reference[:n, :n]), (tables.gamma[m, level], reference[:n, n: n + n_w]),
                              (tables.affine[m, level], reference[:n, -1])):
                scale = max(np.max(np.abs(want)), 1e-300)
                assert np.max(np.abs(got - want)) <= 1e-12 * scale, (vector, level)
        np.testing.assert_array_equal(tables.step_t[m, : n + n_w, :n], np.concatenate([tables.phi[m, -1], tables.gamma[m, -1]], axis=1).T)
        np.testing.assert_array_equal(tables.step_c[m, :n], tables.affine[m, -1])
        assert tables.step_t.shape[1:] == (padded_width(n + n_w), padded_rows(n)) and tables.step_c.shape[1] == padded_rows(n)
        assert not np.any(tables.step_t[m, n + n_w:]) and not np.any(tables.step_t[m, :, n:]) and not np.any(tables.step_c[m, n:])


@pytest.mark.parametrize("stem", ["sicomat_5m4s_axis", "aew_radar_scanner", "emps"])
def test_compiled_mode_algebra_is_the_plant_definition(stem):
    """The compiled [A_m, B_m, e_m] and holding rows of every mode against Plant.affine and
    Plant.holding_rows (numpy, the readable definition), to 1e-12 of the largest entry."""
    (plant, *_), _ = case_setup(stem)
    e = element_arrays(plant)
    aff, hold, key, status = _tables.mode_affines(plant.a, plant.b, e.kind, e.pos, e.vel, e.inj, e.par, e.radix, e.mode_count)
    assert status == 0
    n, n_w = plant.order, plant.b.shape[1]
    by_key = {}
    for vector in plant.all_modes():
        m = plant.mode_index(vector)
        a, b, e = plant.affine(vector)
        want = np.hstack([a, b, e[:, None]])
        np.testing.assert_allclose(aff[m], want, rtol=0, atol=1e-12 * np.max(np.abs(want)), err_msg=str(vector))
        rows = plant.holding_rows(vector)
        np.testing.assert_allclose(hold[m], rows, rtol=0, atol=1e-12 * max(np.max(np.abs(rows)), 1e-300), err_msg=str(vector))
        # modes sharing a key share (A, B) exactly: they share one exponential
        by_key.setdefault(int(key[m]), []).append(m)
    for members in by_key.values():
        for m in members[1:]:
            np.testing.assert_array_equal(aff[m, :, : n + n_w], aff[members[0], :, : n + n_w])


def test_two_stuck_contacts_on_one_motion_are_reported():
    """Two friction contacts on the same body make (R G) singular when both stick."""
    from dataclasses import replace

    (plant, *_), _ = case_setup("emps")
    twin = replace(plant, elements=plant.elements + (replace(plant.elements[0], name="twin"),))
    with pytest.raises(ModelError, match="lock the same motion"):
        mode_tables(twin, 1e-3, 0)


def _guards_say_consistent(guards, m, xw):
    for g in range(guards.count[m]):
        s = guards.c0[m, g]
        for p in range(guards.nnz[m, g]):
            s += guards.val[m, g, p] * xw[guards.idx[m, g, p]]
        sign = guards.sign[m, g]
        value = s if sign > 0 else (-s if sign < 0 else abs(s))
        if value > guards.thr[m, g]:
            return False
    return True


def test_guard_rows_judge_states_like_the_element_tests():
    """Random states near every guard of the radar scanner (Coulomb friction, backlash, end stops):
    the per-mode guard rows and the kernel's element-by-element tests give the same verdict."""
    (plant, controller, *_), _ = case_setup("aew_radar_scanner")
    elements = element_arrays(plant)
    kind, par = elements.kind, elements.par
    tables, guards = mode_tables(plant, controller.base_period, 0)
    _, (el_i, el_v, el_n) = kernel_rows(np.zeros((4, plant.order)), elements)
    rng = np.random.default_rng(7)
    n, n_w = plant.order, plant.b.shape[1]
    # scale states so that positions land near the gaps and limits and rates near zero
    scale = np.max(np.abs(par[:, 2:4][np.abs(par[:, 2:4]) < 1e299]), initial=1e-3)
    checked = disagree = 0
    for vector in plant.all_modes():
        m = plant.mode_index(vector)
        mode = np.array(vector, dtype=np.int64)
        for _ in range(40):
            xw = rng.normal(scale=scale, size=n + n_w)
            x, w = xw[:n], xw[n:]
            expected = _kernel._consistent(x, w, m, mode, kind, par, el_i, el_v, el_n, tables.hold)
            checked += 1
            disagree += expected != _guards_say_consistent(guards, m, xw)
    assert checked == 40 * plant.mode_count()
    assert disagree == 0


def test_piecewise_jerk_sorted_grid_path_is_the_general_one():
    move = trajectory.jerk_limited(0.3, 0.5, 3.0, 40.0, time=0.01, start=0.02)
    t = np.linspace(-0.1, 1.5, 5001)
    shuffled = np.random.default_rng(3).permutation(t.size)
    fast = move.sample(t)
    general = move.sample(t[shuffled])
    for a, b in zip(fast, general):
        np.testing.assert_array_equal(a[shuffled], b)


@pytest.mark.parametrize("move", [
    trajectory.jerk_limited(0.3, 0.5, 3.0, 40.0, time=0.01, start=0.02),
    trajectory.trapezoid(-0.1, 0.2, 2.0, time=0.0),
    trajectory.trapezoid(0.0, 0.2, 2.0, start=0.5),
])
def test_compiled_sampling_of_moves_is_their_sample(move):
    """The simulator's one-pass sampling of a move on the tick grid gives exactly move.sample."""
    h, count = 1.0 / 8000, 12001
    got = _tables.sample_pieces(move.pieces(), h, count)
    for column, want in enumerate(move.sample(np.arange(count) * h)):
        np.testing.assert_array_equal(got[:, column], want)


def test_chunked_recording_matches_one_run():
    """A long run is done in chunks when progress is reported; with a recording step that does not
    divide the chunk the records must still line up with an uninterrupted run."""
    (plant, controller, reference, disturbances, x0), run = case_setup("emps")
    kwargs = dict(duration=run.duration or end_time(reference), reference=reference, disturbances=disturbances, x0=x0, output_step=0.007)
    whole = simulate(plant, controller, **kwargs)
    seen = []
    chunked = simulate(plant, controller, progress=seen.append, **kwargs)
    assert chunked.steps == whole.steps > 20000
    for name in whole.signals:
        np.testing.assert_array_equal(chunked[name], whole[name], err_msg=name)
    np.testing.assert_allclose(whole.time[1] - whole.time[0], 0.007)


def test_first_simulation_compiles_nothing_inside_its_clock():
    """wall_time_s excludes loading the compiled code (ensure_loaded, reported as jit_time_s): in a
    fresh process, a whole simulation must not load or compile any compiled function itself."""
    import subprocess
    import sys

    code = """
import numba, numpy as np
from mechsim.analysis import _kernel, _tables
from mechsim.case import load_case
from mechsim.pipeline import build, simulation_setup
from mechsim.analysis.simulate import simulate
case = load_case(%r)
run = case.analyses.simulate
plant, controller, reference, disturbances, x0 = simulation_setup(case, build(case), run)
_kernel.ensure_loaded()
def state():
    out = {}
    for module in (_kernel, _tables):
        for name, f in vars(module).items():
            if isinstance(f, numba.core.dispatcher.Dispatcher):
                out[module.__name__ + "." + name] = (len(f.overloads), sum(f._cache_hits.values()), sum(f._cache_misses.values()))
    return out
before = state()
simulate(plant, controller, duration=run.duration, reference=reference, disturbances=disturbances, x0=x0)
after = state()
print(sorted(name for name in after if after[name] != before[name]))
""" % str(CASES / "sicomat_5m4s_axis.yaml")
    if not _kernel.HAVE_NUMBA:
        pytest.skip("numba not installed: nothing is compiled")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
