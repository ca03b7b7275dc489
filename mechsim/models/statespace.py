"""A linear state-space model brought from another tool (``model: {type: state_space}``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case.schema import StateSpaceModelSpec
from ..errors import ModelError
from . import register
from .linear import StateSpaceModel


@dataclass(frozen=True, eq=False)
class StateSpaceSystem:
    """A System whose linear part is all there is (no bodies, no non-linear elements)."""

    spec: StateSpaceModelSpec
    linear: StateSpaceModel
    rigid_body_modes: int | None = None

    @property
    def states(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, "") for n in self.linear.state_names)

    @property
    def inputs(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, "") for n in self.linear.input_names)

    @property
    def outputs(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, "") for n in self.linear.output_names)

    def linearize(self, x0=None, u0=None) -> StateSpaceModel:
        return self.linear


def signal_names(given, count: int, prefix: str, what: str, where: str) -> tuple[str, ...]:
    """The case's names of the inputs (or outputs) of a model read from a file, or u1, u2, ... by default."""
    names = tuple(given) if given else tuple(f"{prefix}{i + 1}" for i in range(count))
    if len(names) != count:
        raise ModelError(f"{len(names)} {what} names for {count} {what}s ({where})")
    return names


@register("state_space")
def build_state_space(spec: StateSpaceModelSpec, *, matrices=None) -> StateSpaceSystem:
    """Wrap matrices read by :func:`mechsim.io.models.read_state_space` into a System."""
    if matrices is None:
        raise ModelError("a state_space model needs its matrices (read from the file by the pipeline)")
    a, b, c, d, e = matrices
    inputs = signal_names(spec.inputs, b.shape[1], "u", "input", f"columns of {spec.b}")
    outputs = signal_names(spec.outputs, c.shape[0], "y", "output", f"rows of {spec.c}")
    if e is not None and np.allclose(e, np.eye(e.shape[0]), rtol=0, atol=0):
        e = None
    model = StateSpaceModel(a=a, b=b, c=c, d=d, state_names=tuple(f"x{i + 1}" for i in range(a.shape[0])),
                            input_names=tuple(inputs), output_names=tuple(outputs), e=e)
    return StateSpaceSystem(spec=spec, linear=model)
