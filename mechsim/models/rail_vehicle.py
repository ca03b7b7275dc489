"""Builder of the ``rail_vehicle`` model kind: a case's ``model: {type: rail_vehicle}`` section
becomes a :class:`~mechsim.rail.vehicle.RailVehicle` (schema and checks:
:mod:`mechsim.case.rail_vehicle`)."""

from __future__ import annotations

from ..case.rail_vehicle import RailVehicleModelSpec, check_rail_vehicle_case
from . import register


def contact_model(spec: RailVehicleModelSpec, resolve=None):
    """The contact of the section: a :class:`~mechsim.rail.vehicle.TableContact` read from its
    table (``resolve`` turns the case-relative path into a path) or a cone."""
    from ..rail.tables import read_contact_table, table_columns
    from ..rail.vehicle import ConicalContact, TableContact

    c = spec.contact
    if c.table is not None:
        from ..rail.profiles import read_numeric_table

        path = resolve(c.table) if resolve is not None else c.table
        header, _, _ = read_numeric_table(path)
        columns = {name: name for name in table_columns() if header is not None and name in header}
        table = read_contact_table(path, columns, length_unit=c.length_unit, reference_load=c.reference_load)
        return TableContact(table)
    return ConicalContact(c.conicity, c.nominal_radius, c.half_distance, tuple(c.creep_coefficients), c.reference_load,
                          contact_angle_parameter=c.contact_angle_parameter, roll_parameter=c.roll_parameter)


@register("rail_vehicle", spec=RailVehicleModelSpec, check=check_rail_vehicle_case)
def build_rail_vehicle(spec: RailVehicleModelSpec, *, resolve=None):
    """The vehicle of a ``rail_vehicle`` section at its ``speed``."""
    from ..rail.manchester import manchester_vehicle1

    contact = contact_model(spec, resolve)
    return manchester_vehicle1(contact, speed=spec.speed, creep_law=spec.creep_law, friction=spec.friction,
                               primary_kz=spec.primary_kz)
