r"""A multibody model as a :class:`~mechsim.models.system.System`: what ``simulate``, ``modal``,
``reduce`` and the report ask of it.

:class:`MultibodyDAE` wraps a :class:`~mechsim.multibody.system.MultibodySystem` (and, for the
Stewart platform, its :class:`~mechsim.multibody.stewart.StewartPlatform`):

* **states** ``<body>:x|y|z|e0|e1|e2|e3`` [m, 1] and their rates ``<body>:vx|vy|vz|de0..de3``
  [m/s, 1/s] (centre of mass and Euler parameters); **inputs** the external joint forces
  (``JointForce(external=True)``, N or N m); **outputs** those of the linearisation
  (``<body>:x|y|z|rx|ry|rz|vx|vy|vz|wx|wy|wz``, ``<joint>:q``).
* :meth:`rhs` is the index-1 form ``qdot = v``, ``vdot = a(q, v, t, u)`` from
  ``[[M, Phi_q^T], [Phi_q, 0]] [a; lambda] = [Q; gamma]`` -- exact, but it drifts off the
  position and velocity constraints; the integrators below do not use it.
* :meth:`integrate` runs the index-3 DAE itself (the System protocol's hook for a system with its
  own integrator): HHT-alpha (``solver.method`` ``auto`` or ``hht``, ``solver.alpha``,
  ``solver.step``) or the reference path (``variable``: index 1 with Baumgarte stabilisation,
  ``solve_ivp``). Disturbance signals on inputs act continuously (the input becomes a force
  that is a function of time); the records are every signal of
  :class:`~mechsim.multibody.results.MultibodyResult` (plus the Stewart platform's leg lengths,
  leg forces and joint points) on the recording grid, and :meth:`signals` names them.
* :meth:`linearize` (:func:`mechsim.multibody.linearize.linearize`): a
  :class:`~mechsim.models.linear.SecondOrderModel` in minimal coordinates with the geometric
  stiffness, about the static equilibrium found from the initial configuration (default) or
  about the initial configuration itself -- which must then be an equilibrium, or an
  :class:`~mechsim.errors.AnalysisError` says by how much it is not.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import AnalysisError, ModelError
from ..models.system import ModeFree, SignalInfo
from .elements import JointForce
from .results import MultibodyResult, Signal, build_result
from .system import MultibodySystem

DEFAULT_STEP = 1e-3  # s, HHT step when a case gives none (the seed platform's benchmark step)
# omega^2 below -UNSTABLE * max |omega^2|: a negative stiffness, not the rounding of a zero mode
# (central differences leave ~1e-8 relative on the geometric stiffness)
UNSTABLE = 1e-6


@dataclass(frozen=True, eq=False)
class MultibodyDAE(ModeFree):
    """The System of a multibody model.

    Parameters
    ----------
    system : MultibodySystem
    platform : StewartPlatform, optional
        The Stewart platform the system was built from (adds leg lengths, leg forces and the
        joint points ``leg<i>:base_x|y|z``, ``leg<i>:top_x|y|z`` to the signals).
    linearize_about : {"equilibrium", "initial"}
    independent : tuple of str, optional
        Independent coordinates of the linearisation (``<body>:x|y|z|phix|phiy|phiz``).
    linear_system : MultibodySystem, optional
        The system to linearise when it differs from the simulated one (a Stewart platform
        with compliant legs gets external leg-force inputs for its linear model).
    """

    system: MultibodySystem
    platform: Any = None
    linearize_about: str = "equilibrium"
    independent: tuple[str, ...] | None = None
    linear_system: MultibodySystem | None = None

    rigid_body_modes = None  # counted by modal analysis from the spectrum (leg spins, free bodies)

    # ------------------------------------------------------------------ the assembled model
    @functools.cached_property
    def model(self):
        """The assembled model (consistent initial state; raises ModelError naming the joints)."""
        return self.system.assemble()

    @property
    def name(self) -> str:
        return self.system.name

    @functools.cached_property
    def states(self) -> tuple[SignalInfo, ...]:
        out = []
        for body in self.model.body_names:
            out += [SignalInfo(f"{body}:{a}", "m", f"{a} of the centre of mass of {body}, global") for a in "xyz"]
            out += [SignalInfo(f"{body}:e{k}", "1", f"Euler parameter e{k} of {body}") for k in range(4)]
        for body in self.model.body_names:
            out += [SignalInfo(f"{body}:v{a}", "m/s", f"velocity {a} of the centre of mass of {body}") for a in "xyz"]
            out += [SignalInfo(f"{body}:de{k}", "1/s", f"rate of the Euler parameter e{k} of {body}") for k in range(4)]
        return tuple(out)

    @functools.cached_property
    def inputs(self) -> tuple[SignalInfo, ...]:
        from .linearize import _input_unit

        return tuple(SignalInfo(name, _input_unit(self.model, name), "external force along a joint coordinate")
                     for name in self.model.input_names)

    @functools.cached_property
    def outputs(self) -> tuple[SignalInfo, ...]:
        """Those of the linear model (:func:`mechsim.multibody.linearize.linearize` names them so)."""
        from .elements import Cylindrical, Prismatic, Revolute

        out = []
        for body in self.model.body_names:
            out += [SignalInfo(f"{body}:{a}", "m", "centre of mass, global") for a in "xyz"]
            out += [SignalInfo(f"{body}:r{a}", "rad", "fixed-axis X-Y-Z angle") for a in "xyz"]
            out += [SignalInfo(f"{body}:v{a}", "m/s", "velocity of the centre of mass, global") for a in "xyz"]
            out += [SignalInfo(f"{body}:w{a}", "rad/s", "angular velocity, global") for a in "xyz"]
        for joint in self.system.joints:
            if isinstance(joint, (Revolute, Prismatic, Cylindrical)):
                out.append(SignalInfo(f"{joint.name}:q", "rad" if isinstance(joint, Revolute) else "m", "joint coordinate"))
        return tuple(out)

    def rest_state(self) -> np.ndarray:
        """The assembled initial state ``[q, v]``."""
        return np.concatenate([self.model.initial.q, self.model.initial.v])

    # ------------------------------------------------------------------ System protocol
    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, modes=()) -> np.ndarray:
        n = self.model.n
        x = np.asarray(x, dtype=float)
        a, _ = self.model.solve_accelerations(x[:n], x[n:], float(t), self._inputs(u))
        return np.concatenate([x[n:], a])

    def output(self, t: float, x: np.ndarray, u: np.ndarray, modes=()) -> np.ndarray:
        n = self.model.n
        x = np.asarray(x, dtype=float)
        q, v = x[:n], x[n:]
        a, lam = self.model.solve_accelerations(q, v, float(t), self._inputs(u))
        result = self._result_at(np.array([float(t)]), q[None], v[None], a[None], lam[None], self._inputs(u))
        return np.array([result[s.name][0] for s in self.outputs])

    def _inputs(self, u):
        count = len(self.model.input_names)
        if u is None or count == 0:
            return None if count == 0 else np.zeros(count)
        return np.asarray(u, dtype=float).reshape(count)

    # ------------------------------------------------------------------ linearisation
    @functools.cached_property
    def linearisation(self):
        """The :class:`~mechsim.multibody.linearize.Linearisation` of :meth:`linearize`."""
        from .linearize import linearize

        if self.platform is not None and self.platform.leg_stiffness is None and self.linear_system is None:
            raise AnalysisError(
                f"{self.name}: rigid legs following prescribed strokes leave the platform no degree of freedom (the "
                "degrees of freedom left are the legs' spins about their own axes, without stiffness); give "
                "legs.stiffness for modal analysis and reduction")
        system = self.linear_system or self.system
        model = self.model if system is self.system else system.assemble()
        lin = linearize(model, equilibrium=self.linearize_about == "equilibrium", independent=self.independent)
        if not lin.equilibrium:
            raise AnalysisError(
                f"{self.name}: the initial configuration is not a static equilibrium (a generalised force of "
                f"{lin.residual:.3g} N or N*m is out of balance), so a linear model about it has no modes; "
                "set model.linearization.about: equilibrium")
        import scipy.linalg

        w2 = np.sort(scipy.linalg.eigvals(lin.model.stiffness, lin.model.mass).real)
        if w2.size and w2[0] < -UNSTABLE * max(float(np.max(np.abs(w2))), 1e-300):
            raise AnalysisError(
                f"{self.name}: the static equilibrium found from the initial configuration is unstable (a mode with "
                f"omega^2 = {w2[0]:.4g} 1/s^2 < 0, e.g. a pendulum upright); modes exist about a stable one: start the "
                "model near it, or linearise about: initial at a stable equilibrium")
        return lin

    @property
    def linear(self):
        """The linear model (what reduction and tuning read)."""
        return self.linearisation.model

    def linearize(self, x0=None, u0=None):
        """The :class:`~mechsim.models.linear.SecondOrderModel` in minimal coordinates (see the
        module docstring); ``x0``/``u0`` other than the default are not supported (the
        configuration is the case's)."""
        if x0 is not None or u0 is not None:
            raise ModelError("a multibody model is linearised about its equilibrium or its initial configuration "
                             "(model.linearization); other points are not supported")
        return self.linear

    # ------------------------------------------------------------------ signals
    def _result_at(self, times, hq, hv, ha, hl, u) -> MultibodyResult:
        model = self.model
        sigs = model.sample_signals(times)
        hjf = np.zeros((times.size, model.tables.jc.shape[0]))
        uu = model._inputs(u)
        from . import _kernel as K

        for k in range(times.size):
            K.evaluate(model.tables, model.work, np.ascontiguousarray(hq[k]), np.ascontiguousarray(hv[k]), sigs[k], uu, False)
            hjf[k] = model.work.jforce
        u_hist = np.broadcast_to(uu[: len(model.input_names)], (times.size, len(model.input_names)))
        return self._decorate(build_result(model, self.name, "", times, hq, hv, ha, hl, hjf, sigs, u_hist, {}))

    def _decorate(self, result: MultibodyResult) -> MultibodyResult:
        """Add the Stewart platform's leg lengths, leg forces and joint points."""
        if self.platform is None:
            return result
        from .rotation import matrix_from_parameters

        result = self.platform.signals(result)
        signals = dict(result.signals)
        centre = np.column_stack([result["platform:x"], result["platform:y"], result["platform:z"]])
        rotation = matrix_from_parameters(result.q[:, 3:7])  # the platform is body 0 of the Stewart system
        tops = centre[:, None, :] + np.einsum("kij,lj->kli", rotation, self.platform.geometry.platform)
        for i in range(6):
            for c, axis in enumerate("xyz"):
                base = np.full(result.time.size, self.platform.geometry.base[i, c])
                signals[f"leg{i + 1}:base_{axis}"] = Signal(f"leg{i + 1}:base_{axis}", "m", base,
                                                            f"{axis} of the base joint point of leg {i + 1}, global")
                signals[f"leg{i + 1}:top_{axis}"] = Signal(f"leg{i + 1}:top_{axis}", "m", tops[:, i, c],
                                                           f"{axis} of the platform joint point of leg {i + 1}, global")
        return replace(result, signals=signals)

    @functools.cached_property
    def catalog(self) -> tuple[tuple[str, str, str], ...]:
        """(name, unit, description) of every recorded signal, in the order of the records."""
        init = self.model.initial
        result = self._result_at(np.zeros(1), init.q[None], init.v[None], init.a[None], init.lam[None],
                                 self._inputs(None) if self.model.input_names else None)
        return tuple((s.name, s.unit, s.description) for s in result.signals.values())

    def signals(self, t, x, w, modes) -> list:
        """The recorded signals (``x``: one column per :attr:`catalog` entry)."""
        return [(name, unit, x[:, j], description) for j, (name, unit, description) in enumerate(self.catalog)]

    def _records(self, result: MultibodyResult, keep: np.ndarray) -> np.ndarray:
        return np.column_stack([np.asarray(result.signals[name].values, dtype=float)[keep] for name, _, _ in self.catalog])

    # ------------------------------------------------------------------ integration
    def _forced(self, disturbances) -> "MultibodyDAE":
        """This system with disturbance signals on its inputs as forces that are functions of time."""
        if not disturbances:
            return self
        inputs = set(self.model.input_names)
        signals: dict[str, list] = {}
        for target, signal in disturbances:
            if target not in inputs:
                raise ModelError(f"disturbance input {target!r} is not an input of {self.name!r}; inputs: "
                                 f"{', '.join(sorted(inputs)) or 'none (add a joint_force with input: true)'}")
            signals.setdefault(target, []).append(signal)
        forces = []
        for force in self.system.forces:
            if isinstance(force, JointForce) and force.name in signals:
                force = replace(force, external=False, value=_SignalSum(force.value, tuple(signals[force.name])))
            forces.append(force)
        return replace(self, system=replace(self.system, forces=tuple(forces)))

    def integrate(self, controller, *, duration: float, reference=None, disturbances=(), x0=None, solver=None,
                  output_step: float | None = None, name: str = "run", progress=None):
        """Integrate the DAE from the assembled initial state (see the module docstring).

        Returns
        -------
        mechsim.solvers.records.Records
        """
        from ..solvers.records import Records

        _refuse(controller, reference, x0, self.name)
        method = getattr(solver, "method", "auto")
        step = getattr(solver, "step", None) or DEFAULT_STEP
        forced = self._forced(disturbances)
        model = forced.model
        every = _record_every(output_step, step)
        start = time.perf_counter()
        if method in ("auto", "hht"):
            from .hht import HHT

            sim = HHT(model, step=step, alpha=getattr(solver, "alpha", -0.1))
            _advance(sim, duration, progress)
            integration = time.perf_counter() - start
            result = sim.result(name)
            stats = sim.stats
            described = (f"HHT-alpha (alpha {sim.alpha:g}, h {step:g} s) on the index-3 DAE, Newton on accelerations and "
                         "multipliers")
            notes = (f"largest constraint residual of an accepted step {stats['max_constraint_residual']:.2g} "
                     f"(m, or 1 for orientation equations); {stats['corrections']} Newton corrections, "
                     f"{stats['refactorisations']} factorisations",)
            steps = stats["steps"]
        elif method == "variable":
            from .reference import reference_simulation

            grid = np.linspace(0.0, duration, int(round(duration / (output_step or step))) + 1)
            result = reference_simulation(model, duration, t_eval=grid, method=solver.variable_method, rtol=solver.rtol,
                                          atol=solver.atol, name=name)
            integration = time.perf_counter() - start
            described = result.method
            notes = ()
            steps = int(result.stats.get("rhs_evaluations", 0))
            every = 1
        else:
            raise AnalysisError(f"solver method {method!r} does not integrate a multibody model; use hht (or auto) or "
                                "variable (the reference path)")
        result = forced._decorate(result)
        keep = np.arange(0, result.time.size, every)
        histories = {name_: _input_history(result, name_, disturbances) for name_ in self.model.input_names}
        x = self._records(_with_inputs(result, self, histories), keep)
        inputs = (np.column_stack([histories[name_][keep] for name_ in self.model.input_names])
                  if self.model.input_names else np.zeros((keep.size, 0)))
        return Records(time=result.time[keep], x=x, w=inputs, modes=np.zeros((keep.size, 0), dtype=np.int64),
                       internals=np.zeros((keep.size, 0)), reference=np.zeros((keep.size, 3)), steps=int(steps), events=0,
                       method=described, integration_seconds=integration, notes=notes)


@dataclass(frozen=True)
class _SignalSum:
    """A joint force's constant value plus disturbance signals, as a function of time [N or N m]."""

    value: float
    signals: tuple

    def __call__(self, t: float) -> float:
        tt = np.array([t])
        return float(self.value + sum(float(s.sample(tt)[0][0]) for s in self.signals))


def _input_history(result: MultibodyResult, name: str, disturbances) -> np.ndarray:
    """The values of input ``name`` over a result: the held external input, or the disturbance
    signals that drove it (then it was a force of time in the integrated system)."""
    if f"{name}:input" in result.signals:
        return np.asarray(result[f"{name}:input"], dtype=float)
    total = np.zeros(result.time.size)
    for target, signal in disturbances:
        if target == name:
            total += signal.sample(result.time)[0]
    return total


def _with_inputs(result: MultibodyResult, original: MultibodyDAE, histories: dict) -> MultibodyResult:
    """The result with the ``<input>:input`` signals of the original system (a disturbed input
    became a force of time, which has no input signal)."""
    signals = dict(result.signals)
    for name, unit, description in original.catalog:
        if name not in signals and name.endswith(":input") and name[: -len(":input")] in histories:
            signals[name] = Signal(name, unit, histories[name[: -len(":input")]], description)
    return replace(result, signals=signals)


def _refuse(controller, reference, x0, name: str) -> None:
    if controller is not None:
        raise AnalysisError(f"{name}: a multibody model takes no case-level controller")
    if reference is not None and not _is_zero_constant(reference):
        raise AnalysisError(f"{name}: a multibody model has no reference input; prescribe joint motions with drivers")
    if x0 is not None and np.any(np.asarray(x0) != 0):
        raise AnalysisError(f"{name}: a multibody model starts from its assembled initial state (the bodies' "
                            "positions, orientations and velocities in the model section)")


def _is_zero_constant(signal) -> bool:
    """The zero constant that simulate() passes when a run has no reference."""
    from ..models.trajectory import Constant

    return isinstance(signal, Constant) and signal.value == 0.0


def _record_every(output_step: float | None, step: float) -> int:
    if output_step is None:
        return 1
    ratio = output_step / step
    every = int(round(ratio))
    if every < 1 or abs(ratio - every) > 1e-6 * max(ratio, 1.0):
        raise AnalysisError(f"output_step {output_step:g} s must be a multiple of the integration step {step:g} s")
    return every


def _advance(sim, duration: float, progress, chunk: float | None = None) -> None:
    """Advance to ``duration``, in chunks when a progress callback wants news of a long run."""
    if progress is None:
        sim.advance(duration)
        return
    chunk = chunk or max(duration / 20, sim.step)
    started = time.perf_counter()
    t = 0.0
    while t < duration - 1e-12 * duration:
        t = min(duration, t + chunk)
        sim.advance(t)
        elapsed = time.perf_counter() - started
        fraction = t / duration
        if elapsed / max(fraction, 1e-9) > 2.0:  # only runs expected to take more than ~2 s
            progress(fraction)


__all__ = ["MultibodyDAE", "DEFAULT_STEP"]
