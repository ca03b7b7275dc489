"""The ``rail_contact`` model kind: a wheel/rail profile pair (or a rolling-radius-difference
table) for contact geometry alone. Registered here with its case schema and checks; the work is
in :mod:`mechsim.rail.contact_case`, imported only when a rail case is validated or built (the
rail library compiles numba kernels)."""

from __future__ import annotations

from ..case.schema import RailContactModelSpec
from . import register


def check_rail_contact_case(spec, ctx, base_dir):
    from ..rail.contact_case import check_rail_contact_case as check

    check(spec, ctx, base_dir)


@register("rail_contact", spec=RailContactModelSpec, check=check_rail_contact_case, simulates=False)
def build_rail_contact(spec: RailContactModelSpec, *, resolve=None, contact=None):
    """The :class:`~mechsim.rail.contact_case.RailContactModel` of a ``rail_contact`` section."""
    from ..rail.contact_case import build_rail_contact as build

    return build(spec, resolve=resolve, contact=contact)


__all__ = ["build_rail_contact", "check_rail_contact_case"]
