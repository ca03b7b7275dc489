"""A second-order structural model brought from a finite-element code (``model: {type: second_order}``).

``M q'' + D q' + K q = B u``, ``y = C q + Cv q'`` with M, D, K as the file stores them (dense or
scipy.sparse, never expanded here); D from the file, from Rayleigh coefficients
``D = alpha M + beta K`` or zero. Rigid-body modes (a singular K) are found by the modal analysis
(``omega^2`` below its rigid-body tolerance), since a file carries no topology to count them from.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case.schema import SecondOrderModelSpec
from ..errors import ModelError
from . import register
from .linear import SecondOrderModel
from .statespace import signal_names


@dataclass(frozen=True, eq=False)
class SecondOrderSystem:
    """A System whose linear part is all there is: a second-order model read from a file."""

    spec: SecondOrderModelSpec
    linear: SecondOrderModel
    rigid_body_modes: int | None = None
    notes: tuple[str, ...] = ()

    @property
    def states(self):
        from .system import SignalInfo

        units = self.linear.dof_units
        return (tuple(SignalInfo(f"x:{d}", u) for d, u in zip(self.linear.dof_names, units))
                + tuple(SignalInfo(f"v:{d}", f"{u}/s") for d, u in zip(self.linear.dof_names, units)))

    @property
    def inputs(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, u) for n, u in zip(self.linear.input_names, self.linear.input_units or ("",) * len(self.linear.input_names)))

    @property
    def outputs(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, u) for n, u in zip(self.linear.output_names, self.linear.output_units or ("",) * len(self.linear.output_names)))

    def linearize(self, x0=None, u0=None) -> SecondOrderModel:
        return self.linear


@register("second_order")
def build_second_order(spec: SecondOrderModelSpec, *, matrices=None) -> SecondOrderSystem:
    """Wrap matrices read by :func:`mechsim.io.models.read_second_order` into a System."""
    if matrices is None:
        raise ModelError("a second_order model needs its matrices (read from the file by the pipeline)")
    mass, damping, stiffness, b, cq, cv, notes = matrices
    n = mass.shape[0]
    inputs = signal_names(spec.inputs, b.shape[1], "u", "input", f"columns of {spec.input}")
    outputs = signal_names(spec.outputs, cq.shape[0], "y", "output", f"rows of {spec.output}")
    diagonal = mass.diagonal() if hasattr(mass, "diagonal") else np.diagonal(mass)
    if np.any(diagonal <= 0):
        raise ModelError(f"the mass matrix {spec.mass!r} has a diagonal entry <= 0 (index {int(np.argmin(diagonal))}): "
                         "not positive definite")
    unit = "m" if spec.dof_kind == "linear" else "rad"
    model = SecondOrderModel(
        mass=mass, damping=damping, stiffness=stiffness, input_matrix=b, output_position=cq, output_velocity=cv,
        output_acceleration=np.zeros_like(cq), dof_names=tuple(f"q{i + 1}" for i in range(n)), dof_kinds=(spec.dof_kind,) * n,
        input_names=tuple(inputs), output_names=tuple(outputs),
        output_units=tuple(unit if not np.any(cv[i]) else "" for i in range(cq.shape[0])),
    )
    return SecondOrderSystem(spec=spec, linear=model, notes=notes)
