"""Linear models with named signals: second-order (M, D, K) and first-order state space (A, B, C, D).

Second order is the natural form of a drive train and where modal analysis and physical lumping
live; the first-order form is what simulation, balanced truncation and control use
(pyMOR's ``SecondOrderModel.to_lti()`` split).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError

UNIT_OF_KIND = {"linear": "m", "torsional": "rad"}


def _frozen(array):
    """A read-only float copy (nothing outside can change a model); sparse matrices stay sparse."""
    if hasattr(array, "tocsr"):  # scipy.sparse, detected without importing it
        return array.tocsr().astype(float, copy=True)
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def _dense(matrix) -> np.ndarray:
    return matrix.toarray() if hasattr(matrix, "toarray") else matrix


@dataclass(frozen=True, eq=False)
class SecondOrderModel:
    r"""``M q'' + D q' + K q = B u``,  ``y = Cq q + Cv q' + Ca q''``.

    Attributes
    ----------
    mass, damping, stiffness : (n, n) ndarray
        In SI: kg or kg*m^2 on the diagonal of ``mass`` for a lumped drive train.
    input_matrix : (n, m) ndarray
        Generalised force of each input on each degree of freedom.
    output_position, output_velocity, output_acceleration : (p, n) ndarray
    dof_names : tuple of str
    dof_kinds : tuple of str
        ``"linear"`` (coordinate in m) or ``"torsional"`` (rad), per degree of freedom.
    input_names, output_names : tuple of str
    output_units, input_units : tuple of str
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input_matrix: np.ndarray
    output_position: np.ndarray
    output_velocity: np.ndarray
    output_acceleration: np.ndarray
    dof_names: tuple[str, ...]
    dof_kinds: tuple[str, ...]
    input_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    input_units: tuple[str, ...] = ()
    output_units: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.dof_names)
        for name in ("mass", "damping", "stiffness", "input_matrix", "output_position", "output_velocity", "output_acceleration"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        if self.mass.shape != (n, n) or self.stiffness.shape != (n, n) or self.damping.shape != (n, n):
            raise ModelError(f"M, D and K must be {n}x{n}")
        m = len(self.input_names)
        p = len(self.output_names)
        if self.input_matrix.shape != (n, m):
            raise ModelError(f"input matrix must be {n}x{m}, got {self.input_matrix.shape}")
        for name in ("output_position", "output_velocity", "output_acceleration"):
            if getattr(self, name).shape != (p, n):
                raise ModelError(f"{name} must be {p}x{n}")

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def dof_units(self) -> tuple[str, ...]:
        return tuple(UNIT_OF_KIND[k] for k in self.dof_kinds)

    def to_state_space(self) -> "StateSpaceModel":
        r"""First-order form with ``z = [q, q']`` (DESIGN.md, SICOMAT eq. 12).

        ``A = [[0, I], [-M^-1 K, -M^-1 D]]``, ``B = [[0], [M^-1 B]]``; an acceleration output
        contributes ``Ca M^-1 (B u - K q - D q')``.
        """
        n = self.n_dof
        mass = _dense(self.mass)
        try:
            minv_k = np.linalg.solve(mass, _dense(self.stiffness))
            minv_d = np.linalg.solve(mass, _dense(self.damping))
            minv_b = np.linalg.solve(mass, self.input_matrix)
        except np.linalg.LinAlgError:
            raise ModelError("mass matrix is singular") from None
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv_k, -minv_d]])
        b = np.vstack([np.zeros((n, len(self.input_names))), minv_b])
        ca = self.output_acceleration
        c = np.hstack([self.output_position - ca @ minv_k, self.output_velocity - ca @ minv_d])
        d = ca @ minv_b
        states = tuple(f"x:{d_}" for d_ in self.dof_names) + tuple(f"v:{d_}" for d_ in self.dof_names)
        units = self.dof_units + tuple(f"{u}/s" for u in self.dof_units)
        return StateSpaceModel(
            a=a,
            b=b,
            c=c,
            d=d,
            state_names=states,
            input_names=self.input_names,
            output_names=self.output_names,
            state_units=units,
            input_units=self.input_units,
            output_units=self.output_units,
        )


@dataclass(frozen=True, eq=False)
class StateSpaceModel:
    """``E z' = A z + B u``, ``y = C z + D u`` with named states, inputs and outputs (E = I if None)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    e: np.ndarray | None = None
    state_units: tuple[str, ...] = field(default=())
    input_units: tuple[str, ...] = field(default=())
    output_units: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        for name in ("a", "b", "c", "d"):
            object.__setattr__(self, name, _frozen(np.atleast_2d(getattr(self, name))))
        if self.e is not None:
            object.__setattr__(self, "e", _frozen(self.e))
        n, m, p = len(self.state_names), len(self.input_names), len(self.output_names)
        shapes = {"A": (self.a, (n, n)), "B": (self.b, (n, m)), "C": (self.c, (p, n)), "D": (self.d, (p, m))}
        if self.e is not None:
            shapes["E"] = (self.e, (n, n))
        for label, (matrix, shape) in shapes.items():
            if matrix.shape != shape:
                raise ModelError(f"{label} must be {shape[0]}x{shape[1]}, got {matrix.shape[0]}x{matrix.shape[1]}")
        for label, units, names in (
            ("state", self.state_units, self.state_names),
            ("input", self.input_units, self.input_names),
            ("output", self.output_units, self.output_names),
        ):
            if units and len(units) != len(names):
                raise ModelError(f"{label} units must match {label} names")

    @property
    def order(self) -> int:
        return len(self.state_names)

    def explicit(self) -> "StateSpaceModel":
        """The same model with ``E`` folded into ``A`` and ``B`` (``E`` must be invertible)."""
        if self.e is None:
            return self
        try:
            a = np.linalg.solve(self.e, self.a)
            b = np.linalg.solve(self.e, self.b)
        except np.linalg.LinAlgError:
            raise ModelError("descriptor matrix E is singular; mechsim needs an invertible E") from None
        return StateSpaceModel(a, b, self.c, self.d, self.state_names, self.input_names, self.output_names,
                               None, self.state_units, self.input_units, self.output_units)

    def poles(self) -> np.ndarray:
        import scipy.linalg

        if self.e is None:
            return np.linalg.eigvals(self.a)
        return scipy.linalg.eigvals(self.a, self.e)

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """Complex response ``G(j*omega)`` with shape ``(len(omega), p, m)``.

        Evaluated through a Hessenberg reduction of A, so each frequency costs O(n^2), not O(n^3).
        """
        import scipy.linalg

        model = self.explicit()
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        h, q = scipy.linalg.hessenberg(model.a, calc_q=True)
        bq = q.T @ model.b
        cq = model.c @ q
        n = model.order
        out = np.empty((len(omega), len(self.output_names), len(self.input_names)), dtype=complex)
        eye = np.eye(n)
        for k, w in enumerate(omega):
            # solve (jwI - H) X = Bq; H is upper Hessenberg, a dense solve is still cheap at these sizes
            x = scipy.linalg.solve(1j * w * eye - h, bq, check_finite=False)
            out[k] = cq @ x + model.d
        return out

    def dc_gain(self) -> np.ndarray:
        """Static gain ``D - C A^-1 B``; raises if A is singular (rigid-body or integrating modes)."""
        model = self.explicit()
        try:
            return model.d - model.c @ np.linalg.solve(model.a, model.b)
        except np.linalg.LinAlgError:
            raise ModelError("static gain is infinite: the model has a pole at s = 0 (rigid-body mode)") from None

    def to_control(self):
        """The same model as a python-control ``StateSpace`` with the signal names."""
        import control

        model = self.explicit()
        return control.ss(
            model.a,
            model.b,
            model.c,
            model.d,
            states=list(self.state_names),
            inputs=list(self.input_names),
            outputs=list(self.output_names),
        )
