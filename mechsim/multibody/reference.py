r"""Reference path: index reduction to the acceleration level, integrated by ``scipy.integrate.solve_ivp``.

The index-3 DAE is differentiated twice (index 1): at every right-hand-side call

.. math::

    \begin{bmatrix} M & \Phi_q^T \\ \Phi_q & 0 \end{bmatrix}
    \begin{bmatrix} \ddot q \\ \lambda \end{bmatrix} =
    \begin{bmatrix} Q \\ \gamma - 2\xi\omega_B (\Phi_q \dot q - \nu) - \omega_B^2 \Phi \end{bmatrix}

(Baumgarte 1972: the stabilisation terms vanish on the constraint manifold, so they change
nothing but the drift of a numerical solution), and ``(q, qdot)`` are integrated by an explicit
high-order Runge-Kutta method with tight tolerances. It shares the model's equations (forces,
constraints, Jacobians) with the HHT integrator but not the time discretisation, the Newton
iteration or the multipliers' treatment: the tests pin HHT against it. It is slow (a
factorisation per right-hand side) and not meant for production runs.
"""

from __future__ import annotations

import time as _time

import numpy as np

from ..errors import AnalysisError
from . import _kernel as K
from .results import MultibodyResult, build_result
from .system import Model


def reference_simulation(model: Model, duration: float, *, t_eval=None, method: str = "DOP853", rtol: float = 1e-11,
                         atol: float = 1e-13, baumgarte: float = 20.0, inputs=None, name: str | None = None) -> MultibodyResult:
    """Integrate from ``model.initial`` to ``duration`` and return the signals at ``t_eval``.

    Parameters
    ----------
    model : Model
    duration : float
        [s]
    t_eval : array, optional
        Output times (default 1001 points); accelerations and multipliers are the index-1
        solution at each.
    method, rtol, atol
        Passed to ``solve_ivp`` (absolute tolerance on coordinates and velocities).
    baumgarte : float
        ``omega_B`` [1/s] of the stabilisation (critically damped, ``xi = 1``).
    inputs : sequence, optional
        Constant external inputs (``JointForce(external=True)``), in ``model.input_names`` order.
    """
    from scipy.integrate import solve_ivp

    start = _time.perf_counter()
    T, w = model.tables, model.work
    sv = K.solver(T, 1)
    n, m = model.n, model.m
    u = model._inputs(inputs)
    kp, kd = baumgarte**2, 2.0 * baumgarte
    a = np.empty(n)
    lam = np.empty(m)
    nu = np.zeros(m)

    def solve(t, q, v):
        sig = model.sample_signals([t])[0]
        if model.mj:
            K.constraint_rate(T, w.V, w.W, sig, w.jac, nu[: model.mj])
        if not K.accelerations(T, w, sv, q, v, sig, u, nu, kp, kd, a, lam):
            raise AnalysisError(f"reference path: singular equations at t = {t:.6g} s")
        return a.copy(), lam.copy()

    def rhs(t, y):
        q, v = y[:n], y[n:]
        acc, _ = solve(t, q, v)
        return np.concatenate([v, acc])

    if t_eval is None:
        t_eval = np.linspace(0.0, duration, 1001)
    t_eval = np.asarray(t_eval, dtype=float)
    y0 = np.concatenate([model.initial.q, model.initial.v])
    sol = solve_ivp(rhs, (0.0, duration), y0, method=method, rtol=rtol, atol=atol, t_eval=t_eval)
    if not sol.success:
        raise AnalysisError(f"reference path: solve_ivp failed: {sol.message}")
    hq = np.ascontiguousarray(sol.y[:n].T)
    hv = np.ascontiguousarray(sol.y[n:].T)
    ha = np.empty_like(hq)
    hl = np.empty((t_eval.size, m))
    for k, t in enumerate(t_eval):
        ha[k], hl[k] = solve(t, hq[k], hv[k])
    sigs = model.sample_signals(t_eval)
    hjf = np.zeros((t_eval.size, T.jc.shape[0]))
    for k in range(t_eval.size):
        K.evaluate(T, w, hq[k], hv[k], sigs[k], u, False)
        hjf[k] = w.jforce
    stats = {"steps": int(sol.t.size), "rhs_evaluations": int(sol.nfev), "wall_time_s": _time.perf_counter() - start}
    return build_result(model, name or model.system.name, f"reference(index 1 + Baumgarte, {method}, rtol={rtol:g})",
                        t_eval, hq, hv, ha, hl, hjf, sigs, np.broadcast_to(u[: len(model.input_names)],
                                                                           (t_eval.size, len(model.input_names))), stats)
