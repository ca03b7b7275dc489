"""Case schema and checks of the ``rail_vehicle`` model kind (a railway vehicle on straight track,
:mod:`mechsim.rail.vehicle`) and of its ``critical_speed`` analysis."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from .fields import Context, spec


@dataclass(frozen=True, kw_only=True)
class RailVehicleContactSpec:
    """Wheel/rail contact of every wheelset: a contact table (rigid contact vs lateral shift, as
    `mechsim.rail.compute_contact_table` writes it or a contact pre-processor exports it, columns
    named as mechsim's) or an equivalent cone (conicity and creep coefficients)."""

    __exactly_one__ = (("table", "conicity"),)
    __example__ = "{table: data/rail/s1002_uic60_140_table.csv, length_unit: m, reference_load: 54546 N}"

    table: str | None = spec("Contact table file relative to the case (CSV with a header naming mechsim's table "
                             "columns: y, z, roll, left0_rolling_radius, left0_contact_angle, left0_y, left0_z, "
                             "left0_f11 .. left0_f33 and the same for right0).", default=None)
    length_unit: Literal["m", "mm"] = spec("Unit of the table's lengths (curvatures per unit, f23 in N*unit, f33 in "
                                           "N*unit^2).", default="m")
    reference_load: float = spec("Normal force the creep coefficients of the table (or of creep_coefficients) refer "
                                 "to [N].", dimension="force", minimum=0.0, exclusive=True)
    conicity: float | None = spec("Equivalent conicity of a conical wheel on knife-edge rails (tan gamma_e).",
                                  default=None, minimum=0.0, exclusive=True, maximum=1.0)
    nominal_radius: float = spec("Cone: rolling radius at the centred position [m].", dimension="length",
                                 default=0.46, minimum=0.2, maximum=0.8)
    half_distance: float = spec("Cone: half the distance between the contact points [m].", dimension="length",
                                default=0.75, minimum=0.5, maximum=1.0)
    creep_coefficients: tuple[float, float, float, float] | None = spec(
        "Cone: Kalker's f11, f22 [N], f23 [N*m], f33 [N*m^2] at reference_load.", default=None)
    contact_angle_parameter: float | None = spec("Cone: epsilon, the contact-angle difference 2 epsilon y / e.",
                                                 default=None, default_doc="the conicity (knife-edge rails)")
    roll_parameter: float | None = spec("Cone: sigma, the roll sigma y / e.", default=None,
                                        default_doc="the conicity (knife-edge rails)")


@dataclass(frozen=True, kw_only=True)
class RailVehicleModelSpec:
    """A railway vehicle on straight track: wheelsets (lateral, yaw; height and roll from the
    rigid contact), bogie frames and car body (lateral, vertical, roll, pitch, yaw) in a frame
    moving along the track, linear 3-D suspensions, Kalker creep saturated at mu N."""

    __example__ = "{type: rail_vehicle, vehicle: manchester_vehicle1, speed: 30 m/s, contact: {...}}"

    type: Literal["rail_vehicle"] = spec("Model kind.")
    vehicle: Literal["manchester_vehicle1"] = spec(
        "Built-in vehicle: manchester_vehicle1, the Manchester benchmark passenger coach (Iwnicki 1998) with the "
        "parameters of cases/data/rail/manchester_benchmark_vehicle1_params.json.")
    primary_kz: float | None = spec("Primary vertical stiffness per axlebox [N/m] (the sources disagree: 1.22e6 "
                                    "per axlebox, 1.20e6 in TTB-2D).", dimension="linear_stiffness", default=None,
                                    minimum=0.0, exclusive=True, default_doc="1.22 MN/m")
    contact: RailVehicleContactSpec = spec("Wheel/rail contact.")
    speed: float = spec("Forward speed for simulation runs [m/s].", dimension="velocity", default=30.0, minimum=0.0,
                        exclusive=True)
    creep_law: Literal["shen_hedrick_elkins", "linear"] = spec(
        "Creep forces in simulation: Kalker's linear forces saturated at mu N by Shen-Hedrick-Elkins, or linear.",
        default="shen_hedrick_elkins")
    friction: float = spec("Adhesion coefficient mu.", default=0.3, minimum=0.0, exclusive=True, maximum=1.0)


@dataclass(frozen=True, kw_only=True)
class NonlinearCriticalSpeedSpec:
    """Non-linear critical speed: bisection on decay or growth of a lateral disturbance of the
    leading wheelset, simulated with the vehicle's contact and creep law (fixed-step RK4), and the
    bifurcation diagram (limit-cycle amplitude vs speed) by continuation from high down to low."""

    low: float = spec("A speed expected stable [m/s].", dimension="velocity", minimum=0.0, exclusive=True)
    high: float = spec("A speed expected unstable [m/s].", dimension="velocity", minimum=0.0, exclusive=True)
    disturbance: float = spec("Initial lateral displacement of the leading wheelset [m].", dimension="length",
                              default=5e-3, minimum=0.0, exclusive=True)
    duration: float = spec("Simulated time of each run [s].", dimension="time", default=5.0, minimum=2.0)
    step: float = spec("Integration step [s].", dimension="time", default=5e-4, minimum=1e-4, maximum=2e-3)
    tolerance: float = spec("Width of the final speed bracket [m/s].", dimension="velocity", default=1.0, minimum=0.05)
    speed_step: float = spec("Bifurcation diagram: speed decrement of the continuation from high down to low, each "
                             "speed starting from the state the previous one ended in [m/s].", dimension="velocity",
                             default=2.0, minimum=0.1)


@dataclass(frozen=True, kw_only=True)
class CriticalSpeedSpec:
    """Hunting stability of a rail vehicle: eigenvalues of the linearised vehicle over a speed
    range (root locus, least-damped mode, linear critical speed by root finding, hunting
    frequency) and optionally the non-linear critical speed by simulation."""

    __example__ = "{speeds: [10 m/s, 150 m/s], points: 57, amplitude: 3 mm, nonlinear: {low: 30 m/s, high: 90 m/s}}"

    speeds: tuple[float, float] = spec("Lowest and highest speed of the eigenvalue scan [m/s].", dimension="velocity",
                                       default=(10.0, 150.0), minimum=0.0, exclusive=True)
    points: int = spec("Number of speeds scanned (evenly spaced).", default=57, minimum=2, maximum=1000)
    amplitude: float = spec("Wheelset amplitude of the equivalent conicity (EN 15302 harmonic linearisation of the "
                            "table's Delta r) and of the chords of contact angle and roll used for linearisation [m].",
                            dimension="length", default=3e-3, minimum=0.0, exclusive=True)
    conicity: float | None = spec("Equivalent conicity used for linearisation instead of the table's.", default=None,
                                  minimum=0.0, exclusive=True, default_doc="from the table at amplitude; a cone: its own")
    nonlinear: NonlinearCriticalSpeedSpec | None = spec("Non-linear critical speed by simulation.", default=None)


def check_rail_vehicle_case(case, ctx: Context, base_dir: Path | None) -> None:
    """The contact table exists; a cone has its creep coefficients; the speeds are ordered."""
    model = case.model
    contact = model.contact
    if contact.table is not None and base_dir is not None:
        target = Path(contact.table).expanduser()
        target = target if target.is_absolute() else base_dir / target
        if not target.is_file():
            ctx.error("model.contact.table", f"contact table {target} not found")
    if contact.conicity is not None and contact.creep_coefficients is None:
        ctx.error("model.contact.creep_coefficients", "a conical contact needs Kalker's creep coefficients "
                                                       "[f11, f22, f23, f33]")
    if contact.creep_coefficients is not None and any(not f >= 0 for f in contact.creep_coefficients):
        ctx.error("model.contact.creep_coefficients", "creep coefficients must be >= 0")
    curving = case.analyses.curving
    if curving is not None and base_dir is not None:
        for i, run in enumerate(curving.runs):
            if run.table is not None:
                target = Path(run.table).expanduser()
                target = target if target.is_absolute() else base_dir / target
                if not target.is_file():
                    ctx.error(f"analyses.curving.runs[{i}].table", f"contact table {target} not found")
    if curving is not None and model.contact.table is None and any(r.table for r in curving.runs):
        ctx.error("analyses.curving.runs", "a run's table replaces model.contact.table: give the model a table too")
    cs = case.analyses.critical_speed
    if cs is not None:
        if not cs.speeds[0] < cs.speeds[1]:
            ctx.error("analyses.critical_speed.speeds", f"give the lowest speed first: {cs.speeds}")
        if cs.nonlinear is not None and not cs.nonlinear.low < cs.nonlinear.high:
            ctx.error("analyses.critical_speed.nonlinear", "low must be below high")


@dataclass(frozen=True, kw_only=True)
class CurvingRunSpec:
    """One curving run: the vehicle at a constant speed from straight track through a transition
    onto a circular curve with cant."""

    __example__ = "{name: r1200_c40_v30, radius: 1200 m, cant: 0.027875 rad, speed: 30 m/s}"

    name: str | None = spec("Run name.", default=None, default_doc="curve<i>")
    radius: float = spec("Curve radius [m].", dimension="length", minimum=50.0)
    cant: float = spec("Cant angle towards the curve centre [rad] (e.g. 40/1435 = 0.027875).", dimension="angle",
                       default=0.0, minimum=0.0, maximum=0.15)
    speed: float = spec("Speed [m/s].", dimension="velocity", minimum=0.0, exclusive=True)
    direction: Literal["left", "right"] = spec("Curve direction.", default="left")
    table: str | None = spec("Another contact table for this run (e.g. another rail inclination), relative to the case, "
                             "with the columns and units of model.contact.", default=None,
                             default_doc="model.contact's")


@dataclass(frozen=True, kw_only=True)
class CurvingSpec:
    """Curving runs (simulated with the vehicle's contact and creep law, fixed-step RK4): wheelset
    displacements and yaw, Y, Q, Y/Q and wear numbers on the curve, and the lateral force balance
    sum Y = M (V^2/R cos c - g sin c)."""

    runs: tuple[CurvingRunSpec, ...] = spec("The runs.")
    transition: float = spec("Transition length (curvature and cant linear) [m].", dimension="length", default=50.0,
                             minimum=0.0)
    straight: float = spec("Straight track before the transition, ahead of the leading wheelset [m].",
                           dimension="length", default=20.0, minimum=0.0)
    settle: float = spec("Time on the full curve over which the quasi-static values are averaged [s].",
                         dimension="time", default=1.0, minimum=0.1)
    step: float = spec("Integration step [s].", dimension="time", default=5e-4, minimum=1e-4, maximum=2e-3)
    output_step: float = spec("Recording interval [s].", dimension="time", default=0.01, minimum=0.0, exclusive=True)
