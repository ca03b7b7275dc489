r"""The System protocol: the one joint every model plugs into and every analysis consumes.

A system is physics with named states, inputs and outputs (SI units):

    x' = rhs(t, x, u, modes),      y = output(t, x, u, modes)

``modes`` are the discrete modes of its non-smooth elements (:mod:`mechsim.models.elements`:
friction that sticks or slides, contacts that open and close); a smooth system has none. Analyses
ask only for what the protocol offers:

* ``simulate`` integrates ``rhs`` (with the mode logic: :meth:`initial_modes`, :meth:`guard_excess`,
  :meth:`settle`) in the reference solver, and a piecewise-affine system (one that offers
  ``affine(modes)``, like the lumped drive train's :class:`~mechsim.models.plant.Plant`) also in
  the exact zero-order-hold kernel; the result's signals are :meth:`signals` of the records;
* ``modal``, ``reduce`` and the loop analyses use :meth:`linearize` -- a
  :class:`~mechsim.models.linear.SecondOrderModel` (M, D, K, B, C) or a
  :class:`~mechsim.models.linear.StateSpaceModel` (A, B, C, D), with named signals;
* ``rigid_body_modes`` (known count, or None) tells modal analysis and reduction what to split off.

Adding a model type touches nothing in ``mechsim/analysis``: write the physics as a
:class:`SmoothSystem` (or implement the protocol), a case-schema class for its ``model:`` section,
and register both. A damped pendulum, ``theta'' = -(g/l) sin(theta) - c theta' + u``:

>>> import numpy as np
>>> from dataclasses import dataclass
>>> from mechsim.models.system import SignalInfo, SmoothSystem
>>> @dataclass(frozen=True, eq=False)
... class Pendulum(SmoothSystem):
...     length: float = 1.0       # m
...     damping: float = 0.1      # 1/s
...     states = (SignalInfo("theta", "rad", "angle from the vertical"), SignalInfo("omega", "rad/s", "angular velocity"))
...     inputs = (SignalInfo("u", "rad/s^2", "angular acceleration input"),)
...     outputs = (SignalInfo("tip_x", "m", "horizontal position of the tip"),)
...     def rhs(self, t, x, u, modes=()):
...         return np.array([x[1], -9.81 / self.length * np.sin(x[0]) - self.damping * x[1] + u[0]])
...     def output(self, t, x, u, modes=()):
...         return np.array([self.length * np.sin(x[0])])
>>> pendulum = Pendulum()
>>> model = pendulum.linearize()              # numerical Jacobians about x = 0, u = 0
>>> round(float(np.sqrt(-model.a[1, 0])), 4)  # sqrt(g / l) [rad/s]
3.1321

``mechsim.models.register("pendulum", spec=PendulumSpec)`` then makes ``model: {type: pendulum}``
a valid case; ``tests/test_system_protocol.py`` does exactly that, and simulates, linearises and
reports it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .linear import SecondOrderModel, StateSpaceModel

LinearModel = SecondOrderModel | StateSpaceModel


@dataclass(frozen=True)
class SignalInfo:
    """Name, SI unit and meaning of one state, input or output."""

    name: str
    unit: str
    description: str = ""


@runtime_checkable
class System(Protocol):
    """What analyses may ask of a model (see the module docstring)."""

    states: tuple[SignalInfo, ...]
    inputs: tuple[SignalInfo, ...]
    outputs: tuple[SignalInfo, ...]
    elements: tuple
    rigid_body_modes: int | None

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, modes=()) -> np.ndarray:
        """The state derivative [SI of each state per second]."""

    def output(self, t: float, x: np.ndarray, u: np.ndarray, modes=()) -> np.ndarray:
        """The outputs, in the order of :attr:`outputs`."""

    def initial_modes(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The element modes consistent with state ``x`` under inputs ``u``."""

    def guard_excess(self, x: np.ndarray, u: np.ndarray, modes) -> np.ndarray:
        """For each element, how far its most violated guard is crossed (> 0: crossed; an event
        function for a variable-step solver)."""

    def settle(self, x: np.ndarray, u: np.ndarray, modes, crossed, keep_held=()) -> tuple[np.ndarray, np.ndarray]:
        """New ``(modes, x)`` after the elements marked in ``crossed`` crossed their guards;
        elements in ``keep_held`` stay held whatever their holding force (chattering contacts)."""

    def linearize(self, x0: np.ndarray | None = None, u0: np.ndarray | None = None) -> LinearModel:
        """The linear model about ``(x0, u0)`` (default: the system's rest state), named signals."""

    def signals(self, t: np.ndarray, x: np.ndarray, u: np.ndarray, modes: np.ndarray) -> list:
        """Named signals ``(name, unit, values, description)`` of recorded states, inputs and
        modes (one row per instant) -- what a simulation result shows of this system."""


class ModeFree:
    """The element-mode part of the System protocol for a system without mode elements (smooth
    systems, multibody DAEs): no modes, no guards, nothing to settle."""

    elements = ()

    def initial_modes(self, x, u):
        return np.zeros(0, dtype=np.int64)

    def guard_excess(self, x, u, modes):
        return np.zeros(0)

    def settle(self, x, u, modes, crossed, keep_held=()):
        return np.asarray(modes, dtype=np.int64), np.asarray(x, dtype=float)


@dataclass(frozen=True, eq=False)
class SmoothSystem(ModeFree, ABC):
    """Base of smooth (mode-free) systems: subclasses give ``states``, ``inputs``, ``outputs``,
    ``rhs`` and ``output``; linearisation is by central differences unless overridden."""

    states = ()
    inputs = ()
    outputs = ()
    rigid_body_modes = None

    @abstractmethod
    def rhs(self, t, x, u, modes=()):
        """The state derivative."""

    @abstractmethod
    def output(self, t, x, u, modes=()):
        """The outputs."""

    def rest_state(self) -> np.ndarray:
        return np.zeros(len(self.states))

    def linearize(self, x0=None, u0=None) -> StateSpaceModel:
        """(A, B, C, D) by central differences of ``rhs`` and ``output`` (step 1e-6 of each
        variable's scale, at least 1e-8)."""
        x0 = self.rest_state() if x0 is None else np.asarray(x0, float)
        u0 = np.zeros(len(self.inputs)) if u0 is None else np.asarray(u0, float)

        def jacobian(f, at, other, first):
            columns = []
            for i in range(at.size):
                step = max(1e-6 * abs(at[i]), 1e-8)
                plus, minus = at.copy(), at.copy()
                plus[i] += step
                minus[i] -= step
                hi = f(0.0, plus, other) if first else f(0.0, other, plus)
                lo = f(0.0, minus, other) if first else f(0.0, other, minus)
                columns.append((np.asarray(hi) - np.asarray(lo)) / (2 * step))
            return np.array(columns).T.reshape(-1, at.size)

        a = jacobian(self.rhs, x0, u0, True)
        b = jacobian(self.rhs, u0, x0, False)
        c = jacobian(self.output, x0, u0, True)
        d = jacobian(self.output, u0, x0, False)
        return StateSpaceModel(a, b, c, d, tuple(s.name for s in self.states), tuple(s.name for s in self.inputs),
                               tuple(s.name for s in self.outputs), state_units=tuple(s.unit for s in self.states),
                               input_units=tuple(s.unit for s in self.inputs),
                               output_units=tuple(s.unit for s in self.outputs))

    def signals(self, t, x, u, modes):
        out = [(s.name, s.unit, x[:, i], s.description or "state") for i, s in enumerate(self.states)]
        out += [(s.name, s.unit, u[:, i], s.description or "input") for i, s in enumerate(self.inputs)]
        y = np.array([self.output(ti, xi, ui) for ti, xi, ui in zip(t, x, u)]).reshape(len(t), len(self.outputs))
        out += [(s.name, s.unit, y[:, i], s.description or "output") for i, s in enumerate(self.outputs)]
        return out
