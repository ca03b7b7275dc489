"""Physics: builders from a validated case's ``model`` section to a System. No I/O, no plotting.

A System (:mod:`mechsim.models.system`) is what analyses consume: named states, inputs and
outputs; a right-hand side with the modes of its non-smooth elements; a linearisation. Each
model kind is registered with its builder; :func:`register` with a ``spec`` class also makes the
kind valid in case files (:mod:`mechsim.case.registry`), so a new kind needs no edit anywhere else.
"""

from __future__ import annotations

from typing import Callable

_BUILDERS: dict[str, Callable] = {}


def register(model_type: str, *, spec: type | None = None, check: Callable | None = None, accepts_actuator: bool = False,
             simulates: bool = True):
    """Register a builder ``f(model_spec, **inputs) -> System`` for ``model: {type: model_type}``.

    With ``spec`` (the schema class of the ``model`` section, a frozen dataclass with a
    ``type: Literal[model_type]`` field) the kind becomes valid in case files; ``check(case_spec,
    ctx, base_dir)`` records its problems with key paths; ``accepts_actuator`` allows actuator and
    control sections; ``simulates`` allows ``analyses.simulate``.
    """

    def decorate(builder: Callable) -> Callable:
        _BUILDERS[model_type] = builder
        if spec is not None:
            from ..case.registry import ModelKind, register_kind

            register_kind(ModelKind(model_type, spec, check, accepts_actuator=accepts_actuator, simulates=simulates))
        return builder

    return decorate


def build_system(model_spec, **inputs):
    """Build the System a case's ``model`` section describes."""
    from . import drivetrain, multibody, second_order, statespace  # noqa: F401  (register "lumped", "multibody", "stewart", "second_order", "state_space")
    from . import rail_contact  # noqa: F401  (registers "rail_contact")

    try:
        builder = _BUILDERS[model_spec.type]
    except KeyError:
        raise ValueError(f"no builder for model type {model_spec.type!r}") from None
    return builder(model_spec, **inputs)
