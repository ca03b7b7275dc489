"""Physics: builders from a validated case to a System. No I/O, no plotting.

A *System* is what analyses consume. Every system exposes ``linear`` (a
:class:`~mechsim.models.linear.SecondOrderModel` or
:class:`~mechsim.models.linear.StateSpaceModel`: the model itself if it is linear, its
linearisation otherwise) and ``rigid_body_modes`` (known count, or None). Non-linear systems add
their elements (friction, backlash, ...) beside the linear part, so a multibody model plugs in
beside the lumped drive train through the same registry, without special cases in the pipeline.
"""

from __future__ import annotations

from typing import Callable

_BUILDERS: dict[str, Callable] = {}


def register(model_type: str):
    """Register a builder ``f(model_spec, **inputs) -> System`` for ``model: {type: ...}``."""

    def decorate(builder: Callable) -> Callable:
        _BUILDERS[model_type] = builder
        return builder

    return decorate


def build_system(model_spec, **inputs):
    """Build the System a case's ``model`` section describes."""
    from . import drivetrain, statespace  # noqa: F401  (register "lumped" and "state_space")

    try:
        builder = _BUILDERS[model_spec.type]
    except KeyError:
        raise ValueError(f"no builder for model type {model_spec.type!r}") from None
    return builder(model_spec, **inputs)
