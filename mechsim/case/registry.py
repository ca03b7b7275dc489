"""The model kinds a case's ``model: {type: ...}`` may name, and what each supports.

Each kind has a schema class (the keys of its ``model`` section, a frozen dataclass with a
``type: Literal[...]`` field), an optional check of the whole case (references, dimensions: the
problems carry key paths), and the analyses it supports. The built-in kinds are registered here;
:func:`mechsim.models.register` registers new ones with their builder (a test registers a
pendulum), so the case loader, the pipeline and the analyses take them without edits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from . import fields
from .schema import ModelSpec


@dataclass(frozen=True)
class ModelKind:
    """A ``model: {type: ...}`` kind as the case layer sees it."""

    tag: str
    spec: type
    # check(case_spec, ctx, base_dir): record every problem of a case with this model in ctx
    check: Callable | None = None
    accepts_actuator: bool = False  # actuator and control sections (the cascade through a model input)
    simulates: bool = True  # analyses.simulate (the model is a System with a right-hand side)
    second_order: bool = False  # modal analysis on (M, K), lumping


KINDS: dict[str, ModelKind] = {}


def register_kind(kind: ModelKind) -> None:
    """Make ``model: {type: <kind.tag>}`` valid in case files."""
    if fields.type_tag(kind.spec) != kind.tag:
        raise ValueError(f"{kind.spec.__name__}.type is {fields.type_tag(kind.spec)!r}, not {kind.tag!r}")
    KINDS[kind.tag] = kind
    fields.register_variant(ModelSpec, kind.spec)


def kind_of(model) -> ModelKind:
    return KINDS[model.type]


def _builtin() -> None:
    from . import checks
    from .schema import LumpedModelSpec, SecondOrderModelSpec, StateSpaceModelSpec

    register_kind(ModelKind("lumped", LumpedModelSpec, checks.check_lumped_case, accepts_actuator=True, simulates=True,
                            second_order=True))
    register_kind(ModelKind("state_space", StateSpaceModelSpec, checks.check_model_file, simulates=False))
    register_kind(ModelKind("second_order", SecondOrderModelSpec, checks.check_model_file, simulates=False, second_order=True))
    # the 3-D kinds register themselves with their builders (mechsim.models.register)
    from ..models import multibody  # noqa: F401
    from ..models import rail_contact  # noqa: F401


_builtin()
