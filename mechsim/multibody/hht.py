r"""HHT-alpha integration of the index-3 multibody DAE (Negrut, Rampalli, Ottarsson, Sajdak 2007).

Hilber-Hughes-Taylor as Negrut et al. apply it to index-3 DAEs (*On an implementation of the
Hilber-Hughes-Taylor method in the context of index 3 differential-algebraic equations of
multibody dynamics*, J. Comput. Nonlinear Dynam. 2(1):73-85, 2007; Project Chrono's
``ChTimestepperHHT``): ``alpha in [-1/3, 0]``, ``gamma = 1/2 - alpha``,
``beta = (1 - alpha)^2 / 4``, Newton on accelerations and multipliers, the constraint rows of
the iteration matrix scaled by ``1/(beta h^2)``. Written in the form of Arnold & Bruels
(generalized-alpha with ``alpha_m = 0``, ``alpha_f = -alpha``; *Convergence of the
generalized-alpha scheme for constrained mechanical systems*, Multibody Syst. Dyn. 18:185-202,
2007): per step

.. math::

    a_{n+1} = (1 + \alpha)\,\ddot q_{n+1} - \alpha\,\ddot q_n, \qquad
    q_{n+1} = q_n + h \dot q_n + h^2 (\tfrac12 - \beta)\, a_n + h^2 \beta\, a_{n+1}, \qquad
    \dot q_{n+1} = \dot q_n + h (1 - \gamma)\, a_n + h \gamma\, a_{n+1},

    M(q_{n+1})\,\ddot q_{n+1} + \Phi_q^T \lambda_{n+1} = Q_{n+1}, \qquad \Phi(q_{n+1}, t_{n+1}) = 0,

solved for ``(qdd, lambda)_{n+1}`` with the iteration matrix

.. math::

    \begin{bmatrix} M + (1+\alpha)(\beta h^2 \partial_q R + \gamma h\, \partial_{\dot q} R) & \Phi_q^T \\
    \Phi_q & 0 \end{bmatrix}, \qquad \text{constraint rows} \times \frac{1}{(1+\alpha)\beta h^2}.

For a constant mass matrix this is exactly Negrut's residual ``M a_{n+1}/(1+alpha) +
(Phi_q^T lambda - Q)_{n+1} - alpha/(1+alpha) (Phi_q^T lambda - Q)_n``. With Euler parameters
``M`` depends on ``q``, and that literal form multiplies ``M(q_{n+1})`` by an acceleration
variable that belongs to ``t_{n+1} + alpha h``: measured here, it is only first order in h
(a free spinning body: the error halves with h), while this form is second order in positions,
velocities, accelerations and multipliers (``tests/multibody/test_hht.py``), and its
multipliers balance the inertia exactly at every step. The start is perturbed as Arnold &
Bruels show it must be (``a_0 = qdd(alpha h)``, ``v_0`` offset by ``(1/6 - beta - alpha/2) h^2
qddd``), otherwise a driven coordinate starts with an O(h) oscillation of its reactions (the
seed's "very high oscillation until approximately 1 second").

The matrix is factorised once and reused over many steps (modified Newton, as in Chrono): by
the Schur complement on the joint multipliers with per-body 8x8 blocks, or one dense LU when
force derivatives couple the bodies; it is rebuilt when the step changes, after a step that
needed more than ``refactor_after`` corrections, and when Newton fails (then the step is
retried). A step is accepted only when every constraint holds to ``tolerances.constraint`` and
the dynamic residual is below ``tolerances.force`` times the force scale; otherwise
:class:`~mechsim.errors.AnalysisError`.

``alpha = 0`` is the trapezoidal rule (no numerical damping). On index-3 constraints it is only
weakly stable (Cardona & Geradin 1989): velocity errors across the constraints flip sign every
step and the accelerations and multipliers zig-zag with a growing amplitude. By default the
velocities are then projected onto the velocity constraints after every step
(``project_velocities``), which removes the growth and keeps energy (``tests``: free top and
double pendulum over 10 s, drift below 1e-6).
"""

from __future__ import annotations

import time as _time

import numpy as np

from ..errors import AnalysisError, ModelError
from . import _kernel as K
from .results import MultibodyResult, build_result
from .system import Model, State


class HHT:
    """HHT-alpha integrator of a :class:`~mechsim.multibody.system.Model`, advanced in pieces.

    Parameters
    ----------
    model : Model
    step : float
        Time step h [s].
    alpha : float
        In ``[-1/3, 0]``; default -0.1.
    state : State, optional
        Start here instead of ``model.initial``.
    stiffness : bool or "auto"
        Put ``dF/dq``, ``dF/dv`` (forward differences) into the iteration matrix; "auto": when
        the model has springs, dampers, bushings or joint springs.
    max_iterations : int
        Newton corrections per attempt.
    refactor_after : int
        Rebuild the iteration matrix after a step that needed more corrections than this.
    record : bool
        Keep the state history (for :meth:`result`).
    project_velocities : bool or "auto"
        After each step, project the velocities onto the velocity constraints (mass metric).
        "auto": only for ``alpha = 0``, where index-3 HHT is weakly unstable (the accelerations
        and multipliers zig-zag with a growing amplitude, Cardona & Geradin 1989).
    linear_solver : {"auto", "schur", "dense"}
        "schur": per-body 8x8 blocks and the Schur complement on the joint multipliers (the mass
        matrix is block-diagonal, so this is exact for the approximate iteration matrix; ~3x
        faster on the Stewart platform, see ``benchmarks/multibody.py``); "dense": one LU of
        the whole matrix (needed with ``stiffness``: force derivatives couple bodies); "auto":
        "dense" when ``stiffness`` else "schur".

    Examples
    --------
    A pendulum (1 kg point-like body on a revolute joint, 1 m arm) released from horizontal,
    advanced in 1 ms pieces with a held torque input at the pivot -- as a 1 kHz controller would:

    >>> from mechsim.multibody import Body, JointForce, MultibodySystem, Revolute
    >>> pendulum = MultibodySystem(
    ...     bodies=[Body("arm", mass=1.0, inertia=[1e-4, 1e-4, 1e-4], position=[1.0, 0.0, 0.0])],
    ...     joints=[Revolute("pivot", "ground", "arm", point=[0, 0, 0], axis=[0, 0, 1])],
    ...     forces=[JointForce("motor", joint="pivot", external=True)], gravity=[0, -9.81, 0]).assemble()
    >>> sim = HHT(pendulum, step=1e-3, alpha=-0.1)
    >>> for k in range(100):
    ...     sim.set_input("motor", 0.0)
    ...     state = sim.advance((k + 1) * 1e-3)
    >>> result = sim.result()
    >>> round(float(result["arm:y"][-1]), 3)  # free fall of the arm's end for 0.1 s: about -g t^2 / 2 at first
    -0.049
    """

    def __init__(self, model: Model, *, step: float, alpha: float = -0.1, state: State | None = None,
                 stiffness="auto", max_iterations: int = 12, refactor_after: int = 2, record: bool = True,
                 linear_solver: str = "auto", project_velocities="auto"):
        if not (-1.0 / 3.0 - 1e-15 <= alpha <= 0.0):
            raise ModelError(f"HHT alpha must be in [-1/3, 0], got {alpha}")
        if not (step > 0 and np.isfinite(step)):
            raise ModelError(f"HHT step must be > 0 s, got {step}")
        self.model = model
        self.step = float(step)
        self.alpha = float(alpha)
        if stiffness == "auto":
            T = model.tables
            stiffness = bool(T.tb.shape[0] or T.bb.shape[0] or np.any(T.jk != 0) or np.any(T.jd != 0))
        self.stiffness = bool(stiffness)
        self.max_iterations = int(max_iterations)
        self.refactor_after = int(refactor_after)
        self.record = record
        # alpha = 0 (the trapezoidal rule) is only weakly stable on index-3 constraints: velocity
        # errors across the constraints flip sign every step and the accelerations and
        # multipliers zig-zag with a growing amplitude (Cardona & Geradin 1989); projecting the
        # velocities onto the velocity constraints after each step removes it
        self.project_velocities = (self.alpha == 0.0) if project_velocities == "auto" else bool(project_velocities)
        start = model.initial if state is None else state
        self._t = float(start.t)
        self._q = np.array(start.q, dtype=float)
        self._v = np.array(start.v, dtype=float)
        self._qdd = np.array(start.a, dtype=float)
        self._lam = np.array(start.lam, dtype=float)
        self._u = np.zeros(max(len(model.input_names), 1))
        self._acc = self._qdd.copy()
        v_exact = self._v.copy()  # reported at the start; the integrator carries the perturbed one
        self._perturb_start()
        self._u_last = self._u.copy()  # the inputs the current (qdd, lambda, a) belong to
        self._restarts = 0
        self._qdd_prev = self._qdd.copy()
        self._lprev = self._lam.copy()
        self._hprev = np.zeros(1)
        if linear_solver not in ("auto", "schur", "dense"):
            raise ModelError(f"linear_solver must be 'auto', 'schur' or 'dense', got {linear_solver!r}")
        if linear_solver == "schur" and self.stiffness:
            raise ModelError("linear_solver='schur' cannot hold the force derivatives (stiffness); use 'dense'")
        self.linear_solver = ("dense" if self.stiffness else "schur") if linear_solver == "auto" else linear_solver
        self._solver = K.solver(model.tables, 0 if self.linear_solver == "dense" else 1)
        self._sv1 = self._solver if self.linear_solver == "schur" else K.solver(model.tables, 1)
        self._h_fact = np.array([np.nan])
        scale = model.force_scale(start)
        self._ftol = model.tolerances.force * scale
        self._ctol = model.tolerances.constraint
        sig = model.sample_signals([self._t])[0]
        K.evaluate(model.tables, model.work, self._q, self._v, sig, self._u, False)
        self._jf0 = model.work.jforce.copy()
        self._stats = np.zeros(7)
        self._pieces: list[tuple] = []
        self._wall = 0.0
        self._integration = 0.0
        if record:
            self._pieces.append((np.array([self._t]), self._q[None].copy(), v_exact[None].copy(), self._qdd[None].copy(),
                                 self._lam[None].copy(), self._jf0[None].copy(), sig[None].copy(), self._u[None].copy()))

    def _perturb_start(self) -> None:
        """Perturbed starting values (Arnold & Bruels 2007, *Convergence of the generalized-alpha
        scheme for constrained mechanical systems*, Multibody Syst. Dyn. 18:185-202).

        The smooth discrete solution of HHT (generalized-alpha with alpha_m = 0,
        alpha_f = -alpha) has ``a_n = qdd(t_n + alpha h) + O(h^2)`` and
        ``v_n = v(t_n) + d h^2 qddd + O(h^3)`` with ``d = 1/6 - beta - alpha/2`` (Taylor expansion
        of the Newmark formulas with the positions exact). Along constraints the positions are
        exact, so a start that misses these offsets excites the spurious oscillation of the
        accelerations and multipliers at O(1/h^2) times the offset -- an O(h) transient instead
        of O(h^2). The jerk ``qddd(0)`` is the directional derivative of the index-1
        accelerations ``a(q, v, t)`` along ``(v, qdd, 1)``, a forward difference over
        ``delta = 1e-3 h`` (exact for a linear system: no ``delta^2`` term for a stiff mode to
        amplify)."""
        h = self.step
        delta = 1e-3 * h
        q_d = self._q + delta * self._v
        v_d = self._v + delta * self._qdd
        a_d, _ = self.model.solve_accelerations(q_d, v_d, self._t + delta, None if not self.model.input_names else self._u)
        jerk = (a_d - self._qdd) / delta
        beta = 0.25 * (1.0 - self.alpha) ** 2
        self._acc = self._qdd + self.alpha * h * jerk
        self._v = self._v + (1.0 / 6.0 - beta - self.alpha / 2.0) * h * h * jerk

    # ------------------------------------------------------------------ inputs and state
    @property
    def time(self) -> float:
        return self._t

    @property
    def state(self) -> State:
        return State(self._t, self._q.copy(), self._v.copy(), self._qdd.copy(), self._lam.copy())

    def set_input(self, name: str, value: float) -> None:
        """Set an external input (``JointForce(external=True)``), held until changed."""
        try:
            index = self.model.input_names.index(name)
        except ValueError:
            raise ModelError(f"no external input {name!r}; inputs: {', '.join(self.model.input_names) or 'none'}") from None
        self._u[index] = float(value)

    def _restart_for_inputs(self) -> None:
        """The inputs changed since the last step: a jump of the forcing at ``t_n``. Re-solve the
        index-1 equations for ``qdd_n`` and ``lambda_n`` with the new inputs and keep the smooth
        part of the algorithmic acceleration's lag, ``a_n <- qdd_n(new) + (a_n - qdd_n(old))``;
        without this the jump would leave an O(h) velocity error (HHT's ``a_n`` carries the old
        forcing into the next step)."""
        model = self.model
        sig = model.sample_signals([self._t])[0]
        nu = np.zeros(model.m)
        K.evaluate(model.tables, model.work, self._q, self._v, sig, self._u, False)
        if model.mj:
            K.constraint_rate(model.tables, model.work.V, model.work.W, sig, model.work.jac, nu[: model.mj])
        qdd = np.empty(model.n)
        lam = np.empty(model.m)
        if not K.accelerations(model.tables, model.work, self._sv1, self._q, self._v, sig, self._u, nu, 0.0, 0.0, qdd, lam):
            raise AnalysisError(f"HHT: singular equations at t = {self._t:.6g} s")
        self._acc = qdd + (self._acc - self._qdd)
        self._qdd = qdd
        self._lam = lam
        self._qdd_prev = qdd.copy()
        self._lprev = lam.copy()
        self._hprev[0] = 0.0
        self._u_last = self._u.copy()
        self._restarts += 1

    def set_inputs(self, values: dict) -> None:
        for name, value in values.items():
            self.set_input(name, value)

    # ------------------------------------------------------------------ stepping
    def advance(self, t_next: float) -> State:
        """Integrate from the current time to ``t_next`` with steps ``h`` (the last one shorter if
        ``t_next - t`` is not a multiple of ``h``), external inputs held constant.

        Raises
        ------
        AnalysisError
            When Newton does not converge (the time and the residual are named).
        """
        start_wall = _time.perf_counter()
        span = float(t_next) - self._t
        if span <= 0:
            raise ModelError(f"advance: t_next = {t_next} is not after the current time {self._t}")
        count = max(1, int(np.ceil(span / self.step - 1e-9)))
        times = self._t + self.step * np.arange(count + 1)
        times[-1] = float(t_next)
        if count > 1 and times[-1] - times[-2] < 1e-9 * self.step:
            times = np.delete(times, -2)
            count -= 1
        model = self.model
        if not np.array_equal(self._u, self._u_last):
            self._restart_for_inputs()
        sigs = model.sample_signals(times)
        n, m = model.n, model.m
        hq = np.empty((count, n))
        hv = np.empty((count, n))
        ha = np.empty((count, n))
        hl = np.empty((count, m))
        hjf = np.empty((count, model.tables.jc.shape[0]))
        t0 = _time.perf_counter()
        done = K.hht_run(model.tables, model.work, self._solver, times, sigs, self._u, self.alpha, self._q, self._v, self._acc,
                         self._qdd, self._lam, self._qdd_prev, self._lprev, self._hprev, self._h_fact, self.stiffness, self._ftol, self._ctol,
                         self.max_iterations, self.refactor_after, self.project_velocities, hq, hv, ha, hl, hjf,
                         self._stats)
        self._integration += _time.perf_counter() - t0
        if done < count:
            self._t = float(times[done])
            if self.record and done:
                self._keep(times[1: done + 1], hq[:done], hv[:done], ha[:done], hl[:done], hjf[:done], sigs[1: done + 1])
            if self._stats[4] == 2:
                raise AnalysisError(f"HHT: the iteration matrix is singular at t = {self._stats[5]:.6g} s "
                                    "(a singular configuration, or redundant constraints)")
            raise AnalysisError(
                f"HHT: Newton did not converge in the step ending at t = {self._stats[5]:.6g} s (residual "
                f"{self._stats[6]:.3g} times its tolerance; force tolerance {self._ftol:.3g}, constraint tolerance "
                f"{self._ctol:.3g}); reduce the step, or check for a singular configuration"
            )
        self._t = float(times[-1])
        if self.record:
            self._keep(times[1:], hq, hv, ha, hl, hjf, sigs[1:])
        self._wall += _time.perf_counter() - start_wall
        return self.state

    def _keep(self, times, hq, hv, ha, hl, hjf, sigs) -> None:
        self._pieces.append((times.copy(), hq.copy(), hv.copy(), ha.copy(), hl.copy(), hjf.copy(), sigs.copy(),
                             np.broadcast_to(self._u, (times.size, self._u.size)).copy()))

    @property
    def stats(self) -> dict:
        s = self._stats
        return {"steps": int(s[0]), "corrections": int(s[1]), "refactorisations": int(s[2]), "restarts": self._restarts,
                "max_constraint_residual": float(s[3]), "integration_time_s": self._integration,
                "wall_time_s": self._wall}

    def result(self, name: str | None = None, *, consistent: bool = False) -> MultibodyResult:
        """The recorded history as named signals.

        ``consistent=True`` replaces the accelerations and multipliers by the solution of the
        instantaneous index-1 equations at each recorded (q, v, t) -- exact Newton-Euler balance
        at every output for any alpha, at one factorisation per output.
        """
        if not self.record:
            raise ModelError("this integrator was created with record=False")
        t0 = _time.perf_counter()
        parts = list(zip(*self._pieces))
        times = np.concatenate(parts[0])
        hq, hv, ha, hl, hjf = (np.concatenate(p) for p in parts[1:6])
        sigs = np.concatenate(parts[6])
        u_hist = np.concatenate(parts[7])
        if consistent:
            ha = ha.copy()
            hl = hl.copy()
            for k in range(times.size):
                ha[k], hl[k] = self.model.solve_accelerations(hq[k], hv[k], times[k], u_hist[k][: len(self.model.input_names)])
        stats = self.stats
        result = build_result(self.model, name or self.model.system.name, f"hht(alpha={self.alpha:g}, h={self.step:g} s)",
                              times, hq, hv, ha, hl, hjf, sigs, u_hist, stats)
        result.stats["postprocessing_time_s"] = _time.perf_counter() - t0
        return result


def simulate(model: Model, duration: float, *, step: float, alpha: float = -0.1, **options) -> MultibodyResult:
    """Run the HHT integrator from ``model.initial`` to ``duration`` and return the result."""
    sim = HHT(model, step=step, alpha=alpha, **options)
    sim.advance(duration)
    return sim.result()
