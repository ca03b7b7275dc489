r"""A railway vehicle on straight track: wheelsets, bogie frames and car body with linear suspensions.

Formulation (the usual one for stability studies; e.g. Iwnicki (ed.), *Handbook of Railway
Vehicle Dynamics*, ch. 7; Wickens, *Fundamentals of Rail Vehicle Dynamics*, 2003): small motions
of rigid bodies about their places in a frame that moves along the straight track at the constant
speed ``V``; track frame ``x`` forward, ``y`` to the left, ``z`` up (:mod:`mechsim.rail.geometry`).

* **Suspended bodies** (bogie frames, car body): lateral ``y``, vertical ``z``, roll ``phi``
  (about ``x``), pitch ``theta`` (about ``y``) and yaw ``psi`` (about ``z``); the longitudinal
  motion is left out (no traction on straight track, it does not couple at constant speed).
* **Wheelsets**: lateral ``y`` and yaw ``psi``. Their height and roll follow from the rigid
  wheel/rail contact, ``z(y)`` and ``phi(y)`` of the contact table (or of a conical wheel on
  knife-edge rails), so the two normal forces are the reactions of that constraint: they follow
  from the wheelset's vertical force and roll moment balance (its vertical and roll inertia
  neglected). The wheelset rolls at ``V / r0`` about its axle (spin perturbation neglected); the
  gyroscopic yaw moment ``-I_y (V/r0) phi'`` is kept.
* **Suspensions**: linear 3-D spring-dampers between two bodies at one point (stiffness and
  damping along the track axes, rotational stiffness for bending, torsion and anti-roll bars),
  Maxwell elements (a damper in series with a stiffness along one axis: yaw dampers; one internal
  state each) and lateral bump stops (a dead band, then a stiffness). A body's point ``r`` from
  its centre of mass moves by ``u + theta x r``. The suspensions carry the static weight; in the
  motion about the static state the preload forces of the elements turn with the bodies, which
  gives the gravitational roll stiffness of the suspended bodies (``(theta x r) x f0``).
* **Creep**: Kalker's creepages of each contact from the wheelset's rigid motion (as
  :func:`mechsim.rail.geometry.creepages`), Kalker's linear forces with the coefficients of the
  table scaled to the actual normal force (``a, b ~ N^(1/3)``), saturated at ``mu N`` by the
  Shen-Hedrick-Elkins law (``creep_law="shen_hedrick_elkins"``) or left linear (``"linear"``,
  used for linearisation).

States: every body's coordinates, then their rates, then the Maxwell elements' internal
displacements. SI units (m, rad, m/s, rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal, Sequence

import numpy as np

from ..models.system import SignalInfo, SmoothSystem
from ._vehicle_kernel import CONTACT_COLUMNS, N_OUT, OUT_FIELDS, cone_row, rk4_loop, vehicle_rhs
from ._vehicle_kernel import table_row as kernel_table_row
from .tables import ContactTable

__all__ = ["RigidBodySpec", "SpringDamper", "MaxwellElement", "BumpStop", "ConicalContact", "TableContact",
           "RailVehicle", "Track", "curve_track", "single_wheelset", "GRAVITY", "GROUND", "SUSPENDED_DOFS", "WHEELSET_DOFS"]

GRAVITY = 9.81
GROUND = "ground"  # the frame moving along the track: an element end on it does not move
SUSPENDED_DOFS = ("y", "z", "roll", "pitch", "yaw")
WHEELSET_DOFS = ("y", "yaw")
# index of each coordinate in a body's 6-vector [x, y, z, phi, theta, psi]
_SIX = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}
_UNIT = {"y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}


def _skew(r) -> np.ndarray:
    x, y, z = r
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class RigidBodySpec:
    """A rigid body: ``name``, mass (kg), principal inertias about x, y, z (kg m^2) and the
    position of its centre of mass in the vehicle at rest (m: ``x`` forward from the vehicle
    centre, ``y`` left, ``z`` up from the top of rail). ``wheelset`` marks a wheelset."""

    name: str
    mass: float
    inertia: tuple[float, float, float]
    position: tuple[float, float, float]
    wheelset: bool = False
    payload: float = 0.0  # wheelsets: a further static vertical load (N) from what is not modelled

    def __post_init__(self):
        if self.name == GROUND:
            raise ValueError(f"{GROUND!r} is the fixed track frame, not a body name")
        if not self.mass > 0:
            raise ValueError(f"body {self.name}: mass must be > 0 kg, got {self.mass}")
        if any(not i >= 0 for i in self.inertia):
            raise ValueError(f"body {self.name}: inertias must be >= 0 kg m^2, got {self.inertia}")


@dataclass(frozen=True)
class SpringDamper:
    """Linear 3-D spring-damper between bodies ``first`` and ``second`` at ``point`` (vehicle
    frame at rest, m): force on ``second`` ``f = -K d - C d'`` with ``d`` the displacement of its
    point relative to ``first``'s, ``K = diag(stiffness)`` (N/m), ``C = diag(damping)`` (N s/m)
    along the track axes; ``rotational_stiffness`` (N m/rad, about x, y, z) resists the relative
    rotation (air-spring bending and torsion, anti-roll bar), ``rotational_damping`` (N m s/rad)."""

    name: str
    first: str
    second: str
    point: tuple[float, float, float]
    stiffness: tuple[float, float, float] = (0.0, 0.0, 0.0)
    damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotational_stiffness: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotational_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MaxwellElement:
    """A damper ``damping`` (N s/m) in series with a stiffness ``stiffness`` (N/m) along one track
    axis (``axis`` "x", "y" or "z") between two bodies at ``point`` (a yaw damper with its rubber
    end mounts: a longitudinal one off the centre line). Internal state: the damper's extension."""

    name: str
    first: str
    second: str
    point: tuple[float, float, float]
    axis: Literal["x", "y", "z"]
    stiffness: float
    damping: float

    def __post_init__(self):
        if not (self.stiffness > 0 and self.damping > 0):
            raise ValueError(f"Maxwell element {self.name}: stiffness and damping must be > 0")


@dataclass(frozen=True)
class BumpStop:
    """Lateral bump stop between two bodies at ``point``: no force within ``clearance`` (m) of
    relative lateral displacement, then ``stiffness`` (N/m) on the excess (a bilinear element;
    not linearised: it is slack about the straight-track equilibrium)."""

    name: str
    first: str
    second: str
    point: tuple[float, float, float]
    clearance: float
    stiffness: float


# ----------------------------------------------------------------------------------- contact
@dataclass(frozen=True)
class ContactValues:
    """Rigid contact of a yaw-free wheelset at one lateral displacement (per side: left, right)."""

    z: float  # axle height above the top of rail, relative to y = 0 (m)
    roll: float  # rad
    dz: float  # dz/dy
    droll: float  # dphi/dy (1/m)
    radius: np.ndarray  # rolling radii (m)
    angle: np.ndarray  # contact angles (rad, positive leaning inward)
    point_y: np.ndarray  # contact point, track frame (m)
    point_z: np.ndarray  # (m), relative to the axle centre at y = 0 height
    f: np.ndarray  # (2, 4) creep coefficients f11, f22, f23, f33 at the reference load


@dataclass(frozen=True)
class ConicalContact:
    r"""Conical wheels on knife-edge rails (or an equivalent cone): the linear contact model.

    ``r = r0 +- lambda y``, roll ``phi = sigma y / e``, contact angles
    ``gamma = gamma0 +- epsilon y / e`` (left +, right -), contact points on the rails at
    ``y = +-e``. Pure cones on knife-edge rails have ``sigma = epsilon = lambda`` (the default);
    the gravitational stiffness is then ``W lambda / e`` (Wickens 2003, sec. 2.4).

    Parameters
    ----------
    conicity : float
        ``lambda`` (tan gamma_e), e.g. the EN 15302 equivalent conicity.
    radius : float
        Nominal rolling radius ``r0`` (m).
    half_distance : float
        Half the distance between the contact points ``e`` (m).
    creep : tuple of 4 floats
        ``f11, f22`` (N), ``f23`` (N m), ``f33`` (N m^2) at ``reference_load``, both wheels.
    reference_load : float
        Normal force (N) the creep coefficients refer to.
    contact_angle_parameter, roll_parameter : float, optional
        ``epsilon`` and ``sigma`` (default ``lambda``).
    contact_angle : float, optional
        ``gamma0``, the contact angle at ``y = 0`` (default ``lambda``); 0 gives the textbook
        model with level contact planes (creep forces in the track plane).
    """

    conicity: float
    radius: float
    half_distance: float
    creep: tuple[float, float, float, float]
    reference_load: float
    contact_angle_parameter: float | None = None
    roll_parameter: float | None = None
    contact_angle: float | None = None

    @property
    def gamma0(self) -> float:
        """Contact angle at ``y = 0`` (rad; default ``lambda``, the cone's own)."""
        return self.conicity if self.contact_angle is None else self.contact_angle

    @property
    def epsilon(self) -> float:
        return self.conicity if self.contact_angle_parameter is None else self.contact_angle_parameter

    @property
    def sigma(self) -> float:
        return self.conicity if self.roll_parameter is None else self.roll_parameter

    @property
    def nominal_radius(self) -> float:
        return self.radius

    def kernel_args(self):
        """(contact_kind, cone, grid, values) of the compiled right-hand side."""
        cone = np.array([self.conicity, self.radius, self.half_distance, self.epsilon, self.sigma, self.gamma0,
                         *self.creep], dtype=float)
        return 0, cone, np.zeros(2), np.zeros((2, CONTACT_COLUMNS))

    def at(self, y: float) -> ContactValues:
        _, cone, _, _ = self.kernel_args()
        row = np.empty(CONTACT_COLUMNS)
        cone_row(float(y), cone[0], cone[1], cone[2], cone[3], cone[4], cone[5], cone[6:10], row)
        return _values(row)


def _values(row) -> ContactValues:
    return ContactValues(z=row[0], roll=row[1], dz=row[2], droll=row[3], radius=row[4:6].copy(), angle=row[6:8].copy(),
                         point_y=row[8:10].copy(), point_z=row[10:12].copy(), f=row[12:20].reshape(2, 4).copy())


_TABLE_FIELDS = ("rolling_radius", "contact_angle", "y", "z", "f11", "f22", "f23", "f33")


@dataclass(frozen=True, eq=False)
class TableContact:
    """Rigid contact from a :class:`~mechsim.rail.tables.ContactTable` (slot 0: the touching
    points), interpolated linearly in ``y``; ``z'`` and ``phi'`` from the table's differences."""

    table: ContactTable
    _values: np.ndarray = field(init=False, repr=False)
    _z0: float = field(init=False, repr=False)
    _r0: float = field(init=False, repr=False)

    def __post_init__(self):
        t = self.table
        need = ["z", "roll"] + [f"{s}0_{n}" for s in ("left", "right") for n in _TABLE_FIELDS]
        missing = [c for c in need if not t.has(c)]
        if missing:
            raise ValueError(f"contact table from {t.source} lacks the column(s) {', '.join(missing)} a vehicle needs")
        if t.reference_load is None:
            raise ValueError(f"contact table from {t.source}: the reference load of its creep coefficients is not known")
        cols = np.column_stack([t.column(c) for c in need])
        bad = ~np.isfinite(cols)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(f"contact table from {t.source}: {need[j]} is not finite at y = {t.grid[i]:.6g} m")
        dz = np.gradient(t.column("z"), t.grid)
        droll = np.gradient(t.column("roll"), t.grid)
        z0 = float(np.interp(0.0, t.grid, t.column("z")))
        r0 = 0.5 * float(np.interp(0.0, t.grid, t.column("left0_rolling_radius"))
                         + np.interp(0.0, t.grid, t.column("right0_rolling_radius")))

        def col(name):
            return t.column(name)

        values = np.column_stack(
            [col("z") - z0, col("roll"), dz, droll]
            + [col(f"{side}0_{name}") - (z0 if name == "z" else 0.0) for name in ("rolling_radius", "contact_angle", "y", "z")
               for side in ("left", "right")]
            + [col(f"{side}0_{f}") for side in ("left", "right") for f in ("f11", "f22", "f23", "f33")])
        object.__setattr__(self, "_values", np.ascontiguousarray(values))
        object.__setattr__(self, "_z0", z0)
        object.__setattr__(self, "_r0", r0)

    def kernel_args(self):
        return 1, np.zeros(10), self.table.grid, self._values

    @property
    def nominal_radius(self) -> float:
        """Mean rolling radius of the two wheels at ``y = 0`` (m)."""
        return self._r0

    @property
    def reference_load(self) -> float:
        return float(self.table.reference_load)

    @property
    def y_range(self) -> tuple[float, float]:
        return float(self.table.grid[0]), float(self.table.grid[-1])

    def at(self, y: float) -> ContactValues:
        row = np.empty(CONTACT_COLUMNS)
        kernel_table_row(self.table.grid, self._values, float(y), row)
        return _values(row)

    def linear(self, amplitude: float, conicity: float) -> ConicalContact:
        """The equivalent cone about ``y = 0`` for linearisation: ``lambda = conicity`` (the EN
        15302 equivalent conicity at ``amplitude``), ``epsilon`` and ``sigma`` from the table's
        chords over ``+-amplitude``, ``e`` and ``f_ij`` from the table at ``y = 0``."""
        plus, minus, zero = self.at(amplitude), self.at(-amplitude), self.at(0.0)
        e = 0.5 * (zero.point_y[0] - zero.point_y[1])
        d_gamma = ((plus.angle[0] - plus.angle[1]) - (minus.angle[0] - minus.angle[1])) / (2 * amplitude)
        d_roll = (plus.roll - minus.roll) / (2 * amplitude)
        return ConicalContact(conicity, self.nominal_radius, e, tuple(0.5 * (zero.f[0] + zero.f[1])),
                              self.reference_load, contact_angle_parameter=0.5 * e * d_gamma,
                              roll_parameter=e * d_roll, contact_angle=0.5 * float(zero.angle[0] + zero.angle[1]))


Contact = ConicalContact | TableContact


@dataclass(frozen=True, eq=False)
class Track:
    """Track alignment vs distance: curvature (1/m, positive to the left) and cant (rad, the roll
    of the track plane, positive lifting the left rail) linear between the rows of ``table``
    (n, 3): ``s`` (m, ascending), ``kappa``, ``cant``; held beyond its ends. Build it with
    :func:`curve_track`."""

    table: np.ndarray

    def __post_init__(self):
        t = np.ascontiguousarray(self.table, dtype=float)
        if t.ndim != 2 or t.shape[1] != 3 or len(t) < 1 or np.any(np.diff(t[:, 0]) < 0):
            raise ValueError("a track table has rows (s, curvature, cant) with ascending s")
        object.__setattr__(self, "table", t)

    def at(self, s: float) -> tuple[float, float]:
        """(curvature, cant) at ``s`` (m)."""
        return float(np.interp(s, self.table[:, 0], self.table[:, 1])), float(np.interp(s, self.table[:, 0], self.table[:, 2]))


def curve_track(*, radius: float, cant: float, transition: float, straight: float = 50.0, length: float = 1000.0,
                direction: Literal["left", "right"] = "left", start: float = 0.0) -> Track:
    """Straight for ``straight`` m (from ``start``, the vehicle centre's distance at t = 0), a
    transition of ``transition`` m (curvature and cant linear: a clothoid with a linear ramp),
    then the circular curve of ``radius`` (m) with ``cant`` (rad, towards the centre) for
    ``length`` m."""
    if not radius > 0 or transition < 0 or straight < 0 or length <= 0:
        raise ValueError("radius and length must be > 0, transition and straight >= 0")
    sign = 1.0 if direction == "left" else -1.0
    k, c = sign / radius, -sign * abs(cant)  # cant lifts the outer rail: the right one in a left curve
    s0 = start + straight
    rows = [(start - 1e3, 0.0, 0.0), (s0, 0.0, 0.0)]
    if transition > 0:
        rows.append((s0 + transition, k, c))
    else:
        rows.append((s0 + 1e-6, k, c))
    rows.append((rows[-1][0] + length, k, c))
    return Track(np.array(rows))


# ----------------------------------------------------------------------------------- the vehicle
@dataclass(frozen=True, eq=False)
class RailVehicle(SmoothSystem):
    """A railway vehicle on straight track at speed ``speed`` (see the module notes).

    Parameters
    ----------
    bodies : sequence of RigidBodySpec
    elements : sequence of SpringDamper, MaxwellElement, BumpStop
    contact : ConicalContact or TableContact
        The wheel/rail contact of every wheelset.
    speed : float
        Forward speed ``V`` (m/s).
    creep_law : {"shen_hedrick_elkins", "linear"}
    friction : float
        Adhesion coefficient ``mu`` of the saturation.
    name : str
    """

    bodies: tuple[RigidBodySpec, ...]
    suspension: tuple = ()
    contact: Contact = None
    speed: float = 30.0
    creep_law: Literal["shen_hedrick_elkins", "linear"] = "shen_hedrick_elkins"
    friction: float = 0.3
    name: str = "rail_vehicle"
    track: "Track | None" = None
    _m: dict = field(init=False, repr=False)

    inputs = ()
    rigid_body_modes = 0

    def __post_init__(self):
        if self.contact is None:
            raise ValueError("a rail vehicle needs a contact model")
        if not self.speed > 0:
            raise ValueError(f"speed must be > 0 m/s, got {self.speed}")
        if self.creep_law not in ("shen_hedrick_elkins", "linear"):
            raise ValueError(f"creep_law must be shen_hedrick_elkins or linear, not {self.creep_law!r}")
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"body names must be unique: {names}")
        if not any(b.wheelset for b in self.bodies):
            raise ValueError("a rail vehicle needs at least one wheelset")
        object.__setattr__(self, "_m", _assemble(self))

    # ---------------------------------------------------------------- names
    @property
    def states(self) -> tuple[SignalInfo, ...]:
        m = self._m
        q = [SignalInfo(f"{b}.{d}", _UNIT[d], f"{d} of {b}") for b, d in m["coords"]]
        v = [SignalInfo(f"{b}.{d}_rate", _UNIT[d] + "/s", f"rate of {d} of {b}") for b, d in m["coords"]]
        s = [SignalInfo(f"{e.name}.extension", "m", f"damper extension of {e.name}") for e in m["maxwell"]]
        return tuple(q + v + s)

    @property
    def outputs(self) -> tuple[SignalInfo, ...]:
        out = []
        what = {"normal_force": ("N", "normal force on the {side} wheel of {w}"),
                "lateral_force": ("N", "lateral force Y (track frame, to the left) of the {side} rail on the wheel of {w}"),
                "vertical_force": ("N", "vertical force Q (track frame, up) of the {side} rail on the wheel of {w}"),
                "creep_longitudinal": ("N", "longitudinal creep force on the {side} wheel of {w}"),
                "creep_lateral": ("N", "lateral creep force on the {side} wheel of {w} (contact plane, leaning left)"),
                "creepage_longitudinal": ("1", "longitudinal creepage xi, {side} wheel of {w}"),
                "creepage_lateral": ("1", "lateral creepage eta, {side} wheel of {w}"),
                "wear_number": ("N", "wear number T gamma (creep work per distance), {side} wheel of {w}")}
        for w in self.wheelset_names:
            for side in ("left", "right"):
                for name in OUT_FIELDS:
                    unit, text = what[name]
                    out.append(SignalInfo(f"{w}.{side}.{name}", unit, text.format(side=side, w=w)))
        return tuple(out)

    @property
    def linear(self):
        """Model reduction and the loop analyses need inputs and outputs to keep; a rail vehicle on
        straight track has no inputs, so they do not apply (modal analysis and critical_speed do)."""
        from ..errors import AnalysisError

        raise AnalysisError("a rail vehicle has no inputs, so model reduction and loop analyses do not apply to it; "
                            "use modal analysis or analyses.critical_speed")

    def at_speed(self, speed: float, *, creep_law: str | None = None, contact: Contact | None = None,
                 track: "Track | None | bool" = False) -> RailVehicle:
        """The same vehicle at another speed (and creep law, contact or track: None straight)."""
        return replace(self, speed=float(speed), creep_law=creep_law or self.creep_law,
                       contact=contact if contact is not None else self.contact,
                       track=self.track if track is False else track)

    @property
    def n_dof(self) -> int:
        return len(self._m["coords"])

    def coordinate(self, body: str, dof: str) -> int:
        """Index of ``body.dof`` in the state vector."""
        try:
            return self._m["coords"].index((body, dof))
        except ValueError:
            raise KeyError(f"no coordinate {body}.{dof}") from None

    @property
    def wheelset_names(self) -> tuple[str, ...]:
        return tuple(self.bodies[w].name for w in self._m["wheelsets"])

    @property
    def static_wheel_loads(self) -> np.ndarray:
        """Static vertical load of each wheelset on the rails (N), in wheelset order."""
        return self._m["axle_load"].copy()

    # ---------------------------------------------------------------- dynamics
    def _kernel_args(self) -> tuple:
        m = self._m
        kind, cone, grid, values = self.contact.kernel_args()
        return (float(self.speed), self.creep_law == "shen_hedrick_elkins", float(self.friction), m["body_index"],
                m["K_ext"], m["C_ext"], m["F_ext"], m["Minv"], m["body_x"], m["body_mass"], m["body_izz"],
                m["wheelset_rows"], m["axle_mass"],
                m["spin_inertia"], float(self.contact.nominal_radius), float(self.contact.reference_load), kind, cone,
                grid, values, m["maxwell_matrix"], m["maxwell_k"], m["maxwell_c"], m["bump_matrix"], m["bump_gap"],
                m["bump_k"], self._track)

    @property
    def _track(self) -> np.ndarray:
        return np.zeros((0, 3)) if self.track is None else self.track.table

    def rhs(self, t, x, u=(), modes=()):
        return self._evaluate(x, t)[0]

    def output(self, t, x, u=(), modes=()):
        return self._evaluate(x, t)[1]

    def _evaluate(self, x, t=0.0):
        x = np.ascontiguousarray(x, dtype=float)
        dx = np.empty(x.size)
        out = np.empty(N_OUT * len(self._m["wheelsets"]))
        vehicle_rhs(float(t), x, dx, out, *self._kernel_args())
        return dx, out

    def simulate(self, x0, duration: float, step: float, record_every: int = 10):
        """Fixed-step classical Runge-Kutta (order 4, compiled) from ``x0`` over ``duration`` (s).

        Returns ``(t, x, outputs)`` recorded every ``record_every`` steps (and at the start).
        Raises ``FloatingPointError`` when the state stops being finite (a step too long for
        the creep damping ``f22 / (m V)``)."""
        steps = int(math.ceil(duration / step - 1e-9))
        rows = steps // record_every + 1
        x0 = np.ascontiguousarray(x0, dtype=float)
        rec_x = np.zeros((rows, x0.size))
        rec_out = np.zeros((rows, N_OUT * len(self._m["wheelsets"])))
        try:
            written = rk4_loop(x0, steps, float(step), int(record_every), rec_x, rec_out, *self._kernel_args())
        except ZeroDivisionError:  # the geometry degenerated in a diverging run
            raise FloatingPointError("the simulation diverged (the wheelset geometry degenerated); "
                                     "the vehicle is unstable or the step too long") from None
        if written < rows:
            raise FloatingPointError(f"the simulation diverged near t = {written * record_every * step:.4g} s "
                                     f"(step {step:g} s too long for the creep damping?)")
        return np.arange(rows) * record_every * step, rec_x, rec_out

    def rest_state(self) -> np.ndarray:
        return np.zeros(len(self.states))

    def linearize(self, x0=None, u0=None):
        """(A, B, C, D) about ``x0`` (default: centred on straight track) by central differences
        of the right-hand side (steps 1e-7 m, rad and m/s, rad/s); no inputs (``B``, ``D`` empty).
        With ``creep_law="linear"`` and a :class:`ConicalContact` the right-hand side is smooth
        and the differences are exact to rounding."""
        from ..models.linear import StateSpaceModel

        x0 = self.rest_state() if x0 is None else np.asarray(x0, float)
        n = x0.size
        a = np.zeros((n, n))
        c = np.zeros((len(self.outputs), n))
        h = 1.0e-7
        for i in range(n):
            plus, minus = x0.copy(), x0.copy()
            plus[i] += h
            minus[i] -= h
            fp, yp = self._evaluate(plus)
            fm, ym = self._evaluate(minus)
            a[:, i] = (fp - fm) / (2 * h)
            c[:, i] = (yp - ym) / (2 * h)
        states, outputs = self.states, self.outputs
        return StateSpaceModel(a, np.zeros((n, 0)), c, np.zeros((len(outputs), 0)), tuple(s.name for s in states), (),
                               tuple(s.name for s in outputs), state_units=tuple(s.unit for s in states),
                               input_units=(), output_units=tuple(s.unit for s in outputs))


def _assemble(vehicle: RailVehicle) -> dict:
    """Coordinates, the maps from them to body 6-vectors, suspension matrices, static preloads."""
    bodies = vehicle.bodies
    index = {b.name: i for i, b in enumerate(bodies)}
    coords = []
    for b in bodies:
        coords += [(b.name, d) for d in (WHEELSET_DOFS if b.wheelset else SUSPENDED_DOFS)]
    n, nb = len(coords), len(bodies)
    g = np.zeros((6 * nb, n))
    mass = np.zeros(n)
    for j, (name, d) in enumerate(coords):
        i = index[name]
        g[6 * i + _SIX[d], j] = 1.0
        b = bodies[i]
        mass[j] = b.mass if d in ("y", "z") else b.inertia[{"roll": 0, "pitch": 1, "yaw": 2}[d]]
    if np.any(mass <= 0):
        j = int(np.flatnonzero(mass <= 0)[0])
        raise ValueError(f"{coords[j][0]}: inertia about {coords[j][1]} must be > 0")

    def rows(name: str, point) -> np.ndarray:
        """(3, 6 nb): the displacement of ``point`` on body ``name`` from the body 6-vectors."""
        if name == GROUND:
            return np.zeros((3, 6 * nb))
        if name not in index:
            raise ValueError(f"suspension element names an unknown body {name!r} (bodies: {', '.join(index)})")
        i = index[name]
        r = np.asarray(point, float) - np.asarray(bodies[i].position, float)
        t = np.zeros((3, 6 * nb))
        t[:, 6 * i:6 * i + 3] = np.eye(3)
        t[:, 6 * i + 3:6 * i + 6] = -_skew(r)
        return t

    def rot_rows(name: str) -> np.ndarray:
        if name == GROUND:
            return np.zeros((3, 6 * nb))
        i = index[name]
        t = np.zeros((3, 6 * nb))
        t[:, 6 * i + 3:6 * i + 6] = np.eye(3)
        return t

    k6 = np.zeros((6 * nb, 6 * nb))
    c6 = np.zeros((6 * nb, 6 * nb))
    maxwell, maxwell_rows, bumps = [], [], []
    springs = []
    for e in vehicle.suspension:
        if e.first == e.second:
            raise ValueError(f"suspension element {e.name} joins body {e.first} to itself")
        if isinstance(e, SpringDamper):
            t = rows(e.second, e.point) - rows(e.first, e.point)
            k6 += t.T @ np.diag(e.stiffness) @ t
            c6 += t.T @ np.diag(e.damping) @ t
            tr = rot_rows(e.second) - rot_rows(e.first)
            k6 += tr.T @ np.diag(e.rotational_stiffness) @ tr
            c6 += tr.T @ np.diag(e.rotational_damping) @ tr
            springs.append((e, t))
        elif isinstance(e, MaxwellElement):
            axis = "xyz".index(e.axis)
            ta, tb = rows(e.first, e.point)[axis], rows(e.second, e.point)[axis]
            maxwell.append(e)
            maxwell_rows.append((e, ta, tb, e.stiffness, e.damping))
        elif isinstance(e, BumpStop):
            bumps.append((rows(e.first, e.point)[1], rows(e.second, e.point)[1], e.clearance, e.stiffness))
        else:
            raise TypeError(f"unknown suspension element {e!r}")
    # static equilibrium: suspended bodies under gravity, wheelsets held at their places
    free = [j for j in range(6 * nb) if not bodies[j // 6].wheelset and j % 6 != 0]
    weight = np.zeros(6 * nb)
    for i, b in enumerate(bodies):
        weight[6 * i + 2] = -b.mass * GRAVITY
    u_static = np.zeros(6 * nb)
    kff = k6[np.ix_(free, free)]
    try:
        u_static[free] = np.linalg.solve(kff, weight[free])
    except np.linalg.LinAlgError:
        raise ValueError("the suspension does not hold every suspended body (singular stiffness): "
                         "each body needs springs in y, z and about x, y, z") from None
    # preload forces of each element on its bodies, and the geometric stiffness they give
    f0 = np.zeros(6 * nb)
    kgeo = np.zeros((6 * nb, 6 * nb))
    for e, t in springs:
        d = t @ u_static
        f = -np.asarray(e.stiffness) * d  # force on `second`
        f0 += t.T @ f
        for body, sign in ((e.second, 1.0), (e.first, -1.0)):
            if body == GROUND:
                continue
            i = index[body]
            r = np.asarray(e.point, float) - np.asarray(bodies[i].position, float)
            kgeo[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] -= _skew(sign * f) @ _skew(r)
    k_total = k6 + kgeo
    # F0: static suspension forces on the wheelsets (their weight on the rails); on the suspended
    # bodies they cancel gravity, so only the wheelsets' part is kept
    f_static = np.zeros(6 * nb)
    wheelsets = [i for i, b in enumerate(bodies) if b.wheelset]
    axle_mass = np.array([bodies[i].mass for i in wheelsets])
    axle_load = np.zeros(len(wheelsets))
    f_all = -k6 @ u_static  # every element's static force on every body (rotational ones too)
    for k, i in enumerate(wheelsets):
        f_static[6 * i:6 * i + 6] = f_all[6 * i:6 * i + 6]
        f_static[6 * i + 2] -= bodies[i].payload
        axle_load[k] = bodies[i].mass * GRAVITY - f_static[6 * i + 2]
    nmx = len(maxwell_rows)
    maxwell_matrix = np.zeros((nmx, 6 * nb))
    for k, (_, row_a, row_b, _, _) in enumerate(maxwell_rows):
        maxwell_matrix[k] = row_b - row_a
    bump_matrix = np.array([row_b - row_a for row_a, row_b, _, _ in bumps]).reshape(len(bumps), 6 * nb)
    # extended coordinates e = [q, (z, roll) of each wheelset]: the suspension's matrices in them
    nwh = len(wheelsets)
    ext = np.zeros((6 * nb, n + 2 * nwh))
    ext[:, :n] = g
    for k, i in enumerate(wheelsets):
        ext[6 * i + 2, n + 2 * k] = 1.0
        ext[6 * i + 3, n + 2 * k + 1] = 1.0
    body_index = -np.ones((nb, 3), dtype=np.int64)
    position = {c: j for j, c in enumerate(coords)}
    for i, b in enumerate(bodies):
        body_index[i, 0] = position[(b.name, "y")]
        body_index[i, 2] = position[(b.name, "yaw")]
        body_index[i, 1] = n + 2 * wheelsets.index(i) if b.wheelset else position[(b.name, "z")]
    wheelset_rows = np.array([[position[(bodies[i].name, "y")], position[(bodies[i].name, "yaw")], i] for i in wheelsets],
                             dtype=np.int64)
    extra = {"body_index": body_index, "body_x": np.array([b.position[0] for b in bodies], float),
             "body_mass": np.array([b.mass for b in bodies], float), "body_izz": np.array([b.inertia[2] for b in bodies], float),
             "wheelset_rows": wheelset_rows,
             "spin_inertia": np.array([bodies[i].inertia[1] for i in wheelsets], float),
             "maxwell_matrix": np.ascontiguousarray(maxwell_matrix @ ext), "maxwell_k": np.array([e.stiffness for e in maxwell], float),
             "maxwell_c": np.array([e.damping for e in maxwell], float),
             "bump_matrix": np.ascontiguousarray((bump_matrix @ ext).reshape(len(bumps), n + 2 * nwh)),
             "bump_gap": np.array([b[2] for b in bumps], float), "bump_k": np.array([b[3] for b in bumps], float),
             "K_ext": np.ascontiguousarray(ext.T @ k_total @ ext), "C_ext": np.ascontiguousarray(ext.T @ c6 @ ext),
             "F_ext": ext.T @ f_static}
    return {**extra, "coords": coords, "G": g, "Minv": 1.0 / mass, "K": np.ascontiguousarray(k_total), "C": c6, "F0": f_static,
            "maxwell": maxwell, "maxwell_rows": maxwell_rows, "bumps": bumps, "wheelsets": wheelsets,
            "axle_mass": axle_mass, "axle_load": axle_load, "u_static": u_static}




def single_wheelset(contact: Contact, *, mass: float, yaw_inertia: float, spin_inertia: float = 0.0,
                    lateral_stiffness: float = 0.0, yaw_stiffness: float = 0.0, lateral_damping: float = 0.0,
                    yaw_damping: float = 0.0, load: float | None = None, speed: float = 10.0,
                    creep_law: str = "linear", friction: float = 0.3) -> RailVehicle:
    """One wheelset sprung to the track-following frame: ``lateral_stiffness`` (N/m) and
    ``yaw_stiffness`` (N m/rad) as two longitudinal and lateral springs at the axle ends (none:
    a free wheelset); ``load`` (N) on the rails (default its weight)."""
    e = getattr(contact, "half_distance", 0.75)
    payload = 0.0 if load is None else load - mass * GRAVITY
    body = RigidBodySpec("wheelset", mass, (yaw_inertia, spin_inertia, yaw_inertia), (0.0, 0.0, contact.nominal_radius),
                         wheelset=True, payload=payload)
    suspension = []
    if lateral_stiffness or yaw_stiffness or lateral_damping or yaw_damping:
        kx, cx = yaw_stiffness / (2 * e * e), yaw_damping / (2 * e * e)
        for side, name in ((1.0, "left"), (-1.0, "right")):
            suspension.append(SpringDamper(f"primary_{name}", GROUND, "wheelset", (0.0, side * e, contact.nominal_radius),
                                           (kx, 0.5 * lateral_stiffness, 0.0), (cx, 0.5 * lateral_damping, 0.0)))
    return RailVehicle((body,), tuple(suspension), contact, speed=speed, creep_law=creep_law, friction=friction,
                       name="wheelset")


def simulation_result(vehicle: RailVehicle, x0, duration: float, step: float, output_step: float | None, name: str):
    """A :class:`~mechsim.analysis.simulate.SimulationResult` of :meth:`RailVehicle.simulate`
    (compiled fixed-step RK4 of ``step`` s, recorded every ``output_step`` s, default 10 ms):
    every state and output as a named signal."""
    import time

    from ..analysis.simulate import Signal, SimulationResult

    every = max(1, round((output_step or 1e-2) / step))
    start = time.perf_counter()
    t, x, out = vehicle.simulate(x0, duration, step, every)
    wall = time.perf_counter() - start
    signals = {}
    for i, s in enumerate(vehicle.states):
        signals[s.name] = Signal(s.name, s.unit, x[:, i], s.description)
    for i, s in enumerate(vehicle.outputs):
        signals[s.name] = Signal(s.name, s.unit, out[:, i], s.description)
    return SimulationResult(name=name, time=t, signals=signals, simulated_time_s=float(t[-1]), wall_time_s=wall,
                            steps=int(round(duration / step)), events=0, method=f"RK4, fixed step {step:g} s (compiled)",
                            sample_time=None, substeps=None, integration_time_s=wall)
