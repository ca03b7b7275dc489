"""Contact geometry as a case: the ``rail_contact`` model kind and ``analyses.contact_geometry``.

A ``model: {type: rail_contact, ...}`` section names a wheel and a rail profile (the built-in
S1002 and UIC60, or point files), the rail inclination, the gauge, the flange-back spacing and
the nominal rolling radius; instead of the profiles a case may give a rolling-radius-difference
table (top-level ``contact: {delta_r_table: FILE}``, columns ``y`` and ``delta r`` in mm, as the
EN 15302 benchmark gives them). :func:`check_rail_contact_case` records every problem of such a
case with its key (profile files are read and checked here, so ``mechsim validate`` sees a loop
or a gap in a profile); :func:`build_rail_contact` turns the section into a
:class:`RailContactModel`; :func:`contact_geometry` runs the analysis on it:

* a contact table vs lateral displacement ``y`` (:func:`~mechsim.rail.tables.compute_contact_table`:
  rigid contact of a yaw-free wheelset, roll solved or level): rolling-radius difference
  ``Delta r = r_left - r_right``, contact angles, roll and roll coefficient, contact positions on
  wheel and rail;
* the contact points (every local minimum of the wheel/rail distance,
  :func:`~mechsim.rail.geometry.rigid_equilibrium`) at a few ``y``;
* the equivalent conicity ``tan(gamma_e)`` vs amplitude (EN 15302, Annex B by default,
  :func:`~mechsim.rail.conicity.equivalent_conicity`) and Klingel's wavelength, optionally
  compared with a reference table and its tolerance band.

Everything is computed by the library (:mod:`mechsim.rail`); this module only wires the case
to it and keeps the numbers in frozen result objects (SI units inside; ``to_dict`` in mm where
the key says so).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DataError, ModelError

__all__ = ["RailContactModel", "ContactGeometryResult", "ContactGeometrySet", "ContactPointRow", "ConicityCheck",
           "check_rail_contact_case", "build_rail_contact", "contact_geometry", "parse_slope", "entry_names",
           "BUILTIN_WHEELS", "BUILTIN_RAILS", "DEFAULT_AMPLITUDES"]

BUILTIN_WHEELS = ("S1002",)
BUILTIN_RAILS = ("UIC60", "60E1")
#: amplitudes of the equivalent conicity when the case gives none: 0.5 mm to 6 mm (EN 15302 asks for 0 .. 6 mm or more)
DEFAULT_AMPLITUDES = tuple(round(0.5e-3 * k, 7) for k in range(1, 13))
#: the usual single value of EN 15302
STANDARD_AMPLITUDE = 3.0e-3
# compute_contact_table also fills its load-dependent columns (Hertz semi-axes, creep
# coefficients) at a reference normal force; this analysis reports none of them, so the value
# below changes no reported number (the geometry columns do not depend on it)
_TABLE_LOAD = 50.0e3
_SLOPE = re.compile(r"^\s*([0-9.eE+-]+)\s*(?:([/:])\s*([0-9.eE+-]+))?\s*$")
# keys of an entry (and of the model) that only mean something with profiles
_PROFILE_ENTRY_KEYS = ("inclination", "gauge", "lateral_range", "lateral_step", "roll", "contact_points_at")
_PROFILE_MODEL_KEYS = ("inclination", "gauge", "gauge_height", "rail_origin")


class RailContactModelError(ModelError):
    """A rail_contact model that cannot be built, with the case keys it comes from
    (``key_problems``: (key path, message); the pipeline makes FILE:LINE problems of them)."""

    def __init__(self, problems: list[tuple[str, str]]):
        self.key_problems = list(problems)
        super().__init__("; ".join(f"{path}: {message}" for path, message in self.key_problems))


def parse_slope(text) -> float:
    """A rail inclination written ``1/40``, ``1:40`` or ``0.025`` (a slope, tan of the angle).

    >>> parse_slope("1/40"), parse_slope("1:20"), parse_slope(0.025), parse_slope("0")
    (0.025, 0.05, 0.025, 0.0)
    """
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value = float(text)
    else:
        match = _SLOPE.match(str(text))
        if not match:
            raise ValueError(f"cannot read {text!r} as a slope; write 1/40, 1:40 or 0.025")
        try:
            value = float(match.group(1))
            if match.group(2):
                value /= float(match.group(3))
        except (ValueError, ZeroDivisionError):
            raise ValueError(f"cannot read {text!r} as a slope; write 1/40, 1:40 or 0.025") from None
    if not math.isfinite(value) or abs(value) > 0.2:
        raise ValueError(f"{text!r} is not a rail inclination (a slope of at most 0.2, e.g. 1/40 or 1/20)")
    return value


def slope_text(value: float) -> str:
    """``1:40`` for 0.025, ``0`` for upright rails, else the number."""
    if value == 0:
        return "0"
    inverse = 1.0 / value
    return f"1:{inverse:.0f}" if abs(inverse - round(inverse)) < 1e-9 else f"{value:g}"


def entry_names(entries) -> tuple[tuple[str, object], ...]:
    """(name, entry) of ``analyses.contact_geometry``: an entry's own name, else ``contact`` for
    a single entry and ``contact1``, ``contact2``, ... in a list (the rule simulation runs follow)."""
    if entries is None:
        return ()
    listed = isinstance(entries, tuple)
    items = entries if listed else (entries,)
    return tuple((e.name or (f"contact{i + 1}" if listed and len(items) > 1 else "contact"), e)
                 for i, e in enumerate(items))


def _entry_key(entries, index: int) -> str:
    return f"analyses.contact_geometry[{index}]" if isinstance(entries, tuple) else "analyses.contact_geometry"


def _column(name: str):
    """A column given in the case as text: an integer is a 0-based index, anything else a header name."""
    return int(name) if re.fullmatch(r"\d+", name.strip()) else name


# ----------------------------------------------------------------------------------------------
# reading the files a case names
# ----------------------------------------------------------------------------------------------
def read_profile(spec, kind: str, path: Path):
    """The :class:`~mechsim.rail.profiles.Profile` of a ``wheel``/``rail`` file section (raises
    :class:`~mechsim.rail.profiles.ProfileError` naming the file, its line and the point)."""
    from .profiles import read_profile_table, read_simpack_profile

    inclination = parse_slope(spec.inclination)
    fmt = spec.format
    if fmt == "auto":
        fmt = "simpack" if path.suffix.lower() in (".prw", ".prr") else "table"
    if fmt == "simpack":
        return read_simpack_profile(path, kind=kind, smoothing=spec.smoothing, inclination=inclination)
    return read_profile_table(path, kind, columns=tuple(_column(c) for c in spec.columns), length_unit=spec.length_unit,
                              y_axis=spec.y_axis, z_axis=spec.z_axis, inclination=inclination, smoothing=spec.smoothing)


def builtin_profile(name: str, kind: str):
    from .profiles import s1002_wheel, uic60_rail

    if kind == "wheel":
        return s1002_wheel()
    return uic60_rail()


def read_delta_r_table(contact, path: Path) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """``y``, ``Delta r`` (m) and the file lines of a ``contact.delta_r_table`` (DataError with
    the key's column named in the message, ``KeyError(key)`` for a column not in the file)."""
    from .profiles import read_numeric_table

    header, rows, lines = read_numeric_table(path)
    scale = 1.0e-3 if contact.length_unit == "mm" else 1.0
    values = []
    for key in ("y", "delta_r"):
        values.append(_pick(header, rows, getattr(contact.columns, key), f"contact.columns.{key}", str(path)) * scale)
    y, dr = values
    if len(y) < 2:
        raise DataError(str(path), "a delta r table needs at least two rows")
    step = np.diff(y)
    if np.any(step <= 0):
        k = int(np.flatnonzero(step <= 0)[0]) + 1
        raise DataError(str(path), "y must be strictly ascending", line=lines[k])
    return y, dr, lines


class ColumnError(DataError):
    """A column the case names is not in the file: ``key`` is the case key naming it."""

    def __init__(self, file: str, key: str, message: str):
        self.key = key
        super().__init__(file, message)


def _pick(header, rows, name: str, key: str, file: str = "") -> np.ndarray:
    column = _column(name)
    if isinstance(column, int):
        if column >= rows.shape[1]:
            raise ColumnError(file, key, f"column index {column} but the table has {rows.shape[1]} column(s) "
                                         f"(0 .. {rows.shape[1] - 1})")
        return rows[:, column]
    if header is None or column not in header:
        have = f"its header: {', '.join(header)}" if header else "it has no header line; give a 0-based index"
        raise ColumnError(file, key, f"no column {column!r} in the file ({have})")
    return rows[:, header.index(column)]


def read_reference(reference, path: Path) -> dict:
    """The reference conicity table: amplitudes (m), tan(gamma_e) and the band's limits (or None)."""
    from .profiles import read_numeric_table

    header, rows, lines = read_numeric_table(path)
    scale = 1.0e-3 if reference.amplitude_unit == "mm" else 1.0
    cols = reference.columns
    out = {"amplitudes": _pick(header, rows, cols.amplitude, "analyses.contact_geometry.reference.columns.amplitude",
                               str(path)) * scale,
           "tan_gamma_e": _pick(header, rows, cols.tan_gamma_e, "analyses.contact_geometry.reference.columns.tan_gamma_e",
                                str(path))}
    for key in ("upper", "lower"):
        name = getattr(cols, key)
        out[key] = None if name is None else _pick(header, rows, name, f"analyses.contact_geometry.reference.columns.{key}",
                                                   str(path))
    if np.any(out["amplitudes"] <= 0):
        k = int(np.flatnonzero(out["amplitudes"] <= 0)[0])
        raise DataError(str(path), "amplitudes must be > 0", line=lines[k])
    if out["upper"] is not None and out["lower"] is not None and np.any(out["lower"] > out["upper"]):
        k = int(np.flatnonzero(out["lower"] > out["upper"])[0])
        raise DataError(str(path), "the lower limit of the band is above the upper one", line=lines[k])
    return out


# ----------------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------------
def _resolve(base_dir: Path, relative: str) -> Path:
    target = Path(relative).expanduser()
    return target if target.is_absolute() else base_dir / target


def check_rail_contact_case(spec, ctx, base_dir: Path | None) -> None:
    """Every problem of a case with ``model: {type: rail_contact}`` (the profile and table files
    are read when the case has a folder: their problems carry the file's own line too)."""
    from ..io.formats import file_problem
    from .profiles import ProfileError

    model, contact = spec.model, spec.contact
    analyses = spec.analyses
    for key in ("modal", "reduce", "frequency", "tune", "torque_speed", "identify", "kinematics", "simulate"):
        if getattr(analyses, key) is not None:
            ctx.error(f"analyses.{key}", "a rail_contact model is contact geometry only (no masses, no dynamics): its "
                                         "analysis is analyses.contact_geometry")
    if spec.measurement is not None:
        ctx.error("measurement", "a rail_contact model has no simulation to compare with a measurement")
    entries = analyses.contact_geometry
    named = entry_names(entries)
    seen: dict[str, int] = {}
    for i, (name, _) in enumerate(named):
        if name in seen:
            ctx.error(f"{_entry_key(entries, i)}.name", f"entry name {name!r} is used twice")
        seen.setdefault(name, i)
        if not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
            ctx.error(f"{_entry_key(entries, i)}.name", f"{name!r}: an entry name names its table files: use letters, "
                                                       "digits and _ . + - only")
    profiles = model.wheel is not None or model.rail is not None
    if contact is not None:
        if profiles:
            ctx.error("model.wheel" if model.wheel is not None else "model.rail",
                      "contact.delta_r_table replaces the profiles: give the profiles or the table, not both")
        for key in _PROFILE_MODEL_KEYS:
            if f"model.{key}" in ctx.lines:
                ctx.error(f"model.{key}", f"{key} places profiles on the track; a delta r table (contact.delta_r_table) "
                                          "has none: leave it out")
        for i, (_, entry) in enumerate(named):
            for key in _PROFILE_ENTRY_KEYS:
                if f"{_entry_key(entries, i)}.{key}" in ctx.lines:
                    ctx.error(f"{_entry_key(entries, i)}.{key}", f"{key} belongs to contact computed from profiles; "
                                                                  "this case gives a delta r table")
        if base_dir is not None:
            target = _resolve(base_dir, contact.delta_r_table)
            problem = file_problem(target, "delta r table not found")
            if problem:
                ctx.error("contact.delta_r_table", problem)
            else:
                try:
                    read_delta_r_table(contact, target)
                except ColumnError as exc:
                    ctx.error(exc.key, str(exc))
                except DataError as exc:
                    ctx.error("contact.delta_r_table", str(exc))
    else:
        for side, names in (("wheel", BUILTIN_WHEELS), ("rail", BUILTIN_RAILS)):
            value = getattr(model, side)
            if value is None:
                ctx.error("model", f"give the {side} profile (built in: {', '.join(names)}; or {{file: ...}}), "
                                   "or a delta r table in contact.delta_r_table instead of profiles")
            elif isinstance(value, str):
                if value not in names:
                    ctx.error(f"model.{side}", f"{value!r} is not a built-in {side} profile ({', '.join(names)}); "
                                               "give {file: ...} for a profile file")
            else:
                _check_profile_file(ctx, value, side, base_dir, file_problem, ProfileError)
        for i, (_, entry) in enumerate(named):
            key = _entry_key(entries, i)
            if entry.inclination is None and model.inclination is None:
                ctx.error(f"{key}", "give the rail inclination (model.inclination or this entry's inclination: "
                                    "1/40, 1/20, or 0 for upright rails)")
            lo, hi = entry.lateral_range
            if not lo < hi:
                ctx.error(f"{key}.lateral_range", f"give [least, greatest] with least < greatest, got [{lo:g}, {hi:g}] m")
            elif entry.lateral_step >= hi - lo:
                ctx.error(f"{key}.lateral_step", f"the step {entry.lateral_step:g} m is not below the range's "
                                                 f"width {hi - lo:g} m")
            elif (hi - lo) / entry.lateral_step > 20000:
                ctx.error(f"{key}.lateral_step", f"{(hi - lo) / entry.lateral_step:.0f} steps: at most 20000 (each is a "
                                                 "contact search)")
            else:
                for j, y in enumerate(entry.contact_points_at):
                    if not lo <= y <= hi:
                        ctx.error(f"{key}.contact_points_at[{j}]", f"{y * 1000:g} mm lies outside lateral_range "
                                                                  f"[{lo * 1000:g}, {hi * 1000:g}] mm")
        if model.inclination is not None:
            _check_slope(ctx, "model.inclination", model.inclination)
        for i, (_, entry) in enumerate(named):
            if entry.inclination is not None:
                _check_slope(ctx, f"{_entry_key(entries, i)}.inclination", entry.inclination)
    for i, (_, entry) in enumerate(named):
        reference = entry.reference
        key = _entry_key(entries, i)
        if reference is None or base_dir is None:
            continue
        target = _resolve(base_dir, reference.file)
        problem = file_problem(target, "reference table not found")
        if problem:
            ctx.error(f"{key}.reference.file", problem)
            continue
        try:
            read_reference(reference, target)
        except ColumnError as exc:
            ctx.error(exc.key.replace("analyses.contact_geometry", key), str(exc))
        except DataError as exc:
            ctx.error(f"{key}.reference.file", str(exc))


def _check_slope(ctx, key: str, text) -> None:
    try:
        parse_slope(text)
    except ValueError as exc:
        ctx.error(key, str(exc))


def _check_profile_file(ctx, value, side: str, base_dir, file_problem, ProfileError) -> None:
    key = f"model.{side}"
    try:
        inclination = parse_slope(value.inclination)
    except ValueError as exc:
        ctx.error(f"{key}.inclination", str(exc))
        return
    if inclination and side == "wheel":
        ctx.error(f"{key}.inclination", "inclination is the cant drawn into a rail profile's data; a wheel has none")
    if base_dir is None:
        return
    target = _resolve(base_dir, value.file)
    problem = file_problem(target, f"{side} profile not found")
    if problem:
        ctx.error(f"{key}.file", problem)
        return
    try:
        read_profile(value, side, target)
    except ProfileError as exc:
        ctx.error(f"{key}.file", str(exc))
    except DataError as exc:
        ctx.error(f"{key}.file", str(exc))
    except ValueError as exc:  # an argument the reader refuses (a unit, an axis)
        ctx.error(key, str(exc))


# ----------------------------------------------------------------------------------------------
# the model
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RailContactModel:
    """What a ``rail_contact`` section builds: the profiles (or the delta r table) and the wheelset.

    Not a dynamic System: it has no states; :func:`contact_geometry` is its analysis.
    """

    spec: object
    wheelset: object
    wheel: object = None
    rail: object = None
    delta_r_y: np.ndarray | None = None
    delta_r: np.ndarray | None = None
    delta_r_source: str | None = None
    name: str = "rail_contact"

    @property
    def from_table(self) -> bool:
        return self.delta_r is not None

    def track(self, inclination: float, gauge: float):
        from .profiles import TrackGeometry

        s = self.spec
        return TrackGeometry(gauge=gauge, gauge_height=s.gauge_height, inclination=inclination, rail_origin=s.rail_origin)

    def pair(self, inclination: float, gauge: float):
        """The :class:`~mechsim.rail.geometry.WheelsetTrack` (both sides alike) at an inclination and gauge."""
        from .geometry import WheelsetTrack

        return WheelsetTrack.symmetric(self.wheel, self.rail, self.track(inclination, gauge), self.wheelset)


def build_rail_contact(spec, *, resolve=None, contact=None) -> RailContactModel:
    """The :class:`RailContactModel` of a validated ``rail_contact`` section; ``resolve(path)``
    turns the case's relative file names into paths, ``contact`` is the case's ``contact``
    section (a delta r table instead of profiles)."""
    from .profiles import ProfileError, WheelsetGeometry

    resolve = resolve or (lambda p: Path(p))
    try:
        wheelset = WheelsetGeometry(spec.nominal_radius, spec.flange_back_spacing, spec.flange_back_position)
    except ValueError as exc:
        raise RailContactModelError([("model", str(exc))]) from None
    if contact is not None:
        path = resolve(contact.delta_r_table)
        try:
            y, dr, _ = read_delta_r_table(contact, path)
        except ColumnError as exc:
            raise RailContactModelError([(exc.key, str(exc))]) from None
        except DataError as exc:
            raise RailContactModelError([("contact.delta_r_table", str(exc))]) from None
        return RailContactModel(spec, wheelset, delta_r_y=y, delta_r=dr, delta_r_source=str(contact.delta_r_table))
    profiles = {}
    for side in ("wheel", "rail"):
        value = getattr(spec, side)
        if value is None:
            raise RailContactModelError([("model", f"give the {side} profile or contact.delta_r_table")])
        try:
            profiles[side] = (builtin_profile(value, side) if isinstance(value, str)
                              else read_profile(value, side, resolve(value.file)))
        except (ProfileError, DataError) as exc:
            raise RailContactModelError([(f"model.{side}" + ("" if isinstance(value, str) else ".file"), str(exc))]) from None
    return RailContactModel(spec, wheelset, wheel=profiles["wheel"], rail=profiles["rail"])


# ----------------------------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ContactPointRow:
    """One contact point (a local minimum of the wheel/rail distance) at a lateral displacement.

    Lengths in m, angles in rad. ``wheel_lateral``: on the wheel profile, outward from the tape
    circle; ``rail_lateral``, ``rail_vertical``: in the rail profile's own coordinates;
    ``track_lateral``, ``track_height``: the point in the track frame (``y`` to the left, ``z``
    up from the top-of-rail plane); ``gap``: 0 for the touching point of each wheel, the distance
    still open for the others (a flange about to touch); ``contact_angle``: positive leaning
    towards the track centre.
    """

    y: float
    side: str
    touching: bool
    gap: float
    wheel_lateral: float
    wheel_depth: float
    rail_lateral: float
    rail_vertical: float
    track_lateral: float
    track_height: float
    rolling_radius: float
    contact_angle: float

    def to_dict(self) -> dict:
        return {"y_mm": self.y * 1e3, "side": self.side, "touching": self.touching, "gap_mm": self.gap * 1e3,
                "wheel_lateral_mm": self.wheel_lateral * 1e3, "rail_lateral_mm": self.rail_lateral * 1e3,
                "rail_vertical_mm": self.rail_vertical * 1e3, "track_lateral_mm": self.track_lateral * 1e3,
                "track_height_mm": self.track_height * 1e3, "rolling_radius_mm": self.rolling_radius * 1e3,
                "contact_angle_rad": self.contact_angle}


@dataclass(frozen=True, eq=False)
class ConicityCheck:
    """The computed equivalent conicity at a reference's amplitudes against its tolerance band.

    ``inside`` is False where the computed value is outside [lower, upper] or could not be
    computed (``nan``: the oscillation leaves the delta r table); no tolerance is added to the
    file's limits.
    """

    file: str
    amplitudes: np.ndarray
    reference: np.ndarray
    lower: np.ndarray | None
    upper: np.ndarray | None
    computed: np.ndarray

    @property
    def evaluated(self) -> np.ndarray:
        return np.isfinite(self.computed)

    @property
    def inside(self) -> np.ndarray | None:
        if self.lower is None or self.upper is None:
            return None
        return self.evaluated & (self.computed >= self.lower) & (self.computed <= self.upper)

    @property
    def outside_amplitudes(self) -> np.ndarray:
        """Amplitudes (m) at which a computed value lies outside the band."""
        inside = self.inside
        return np.empty(0) if inside is None else self.amplitudes[self.evaluated & ~inside]

    @property
    def largest_deviation(self) -> float:
        ok = self.evaluated
        return float(np.max(np.abs(self.computed[ok] - self.reference[ok]))) if ok.any() else math.nan

    def to_dict(self) -> dict:
        inside = self.inside
        return {"file": self.file, "amplitudes_mm": self.amplitudes * 1e3, "reference": self.reference,
                "lower": self.lower, "upper": self.upper, "computed": self.computed,
                "inside": None if inside is None else inside.tolist(),
                "evaluated": int(self.evaluated.sum()), "outside_amplitudes_mm": self.outside_amplitudes * 1e3,
                "largest_deviation": self.largest_deviation}


@dataclass(frozen=True, eq=False)
class ContactGeometryResult:
    """Contact geometry and equivalent conicity of one wheel/rail pair (one entry of
    ``analyses.contact_geometry``). SI units: m, rad.

    Attributes
    ----------
    name : str
    source : str
        What the numbers come from (the profiles and track, or the delta r table's file).
    inclination, gauge : float or None
        Rail inclination (a slope) and gauge (m) used; None for a delta r table.
    roll : str
        ``"solved"`` or ``"level"`` (None for a table).
    y, delta_r : ndarray
        Lateral displacement of the wheelset (to the left) and ``r_left - r_right``; around a
        jump of the contact point the grid is refined, so the jump is a step 0.1 um wide.
    contact_angle, wheel_lateral, rail_lateral, rolling_radius : ndarray or None
        ``(2, len(y))``: the touching point of the left (row 0) and right (row 1) wheel.
    wheel_roll, roll_coefficient : ndarray or None
        Roll of the wheelset (rad) and ``e d(roll)/dy``.
    contact_points : tuple of ContactPointRow
        Every local minimum at the ``contact_points_at`` displacements, both wheels.
    conicity : ConicityResult
        ``tan(gamma_e)`` and Klingel wavelength vs amplitude.
    standard : ConicityResult
        The same at EN 15302's single amplitude, 3 mm.
    reference : ConicityCheck or None
    wheel_outline, rail_outline : ndarray or None
        ``(n, 2)`` for the figures: the wheel profile ``(lateral from the tape circle, height)``
        with the wheelset centred at nominal height, the rail surface in the same frame.
    notes : tuple of str
    """

    name: str
    source: str
    method: str
    half_contact_distance: float
    nominal_radius: float
    y: np.ndarray
    delta_r: np.ndarray
    conicity: object
    standard: object
    inclination: float | None = None
    gauge: float | None = None
    roll: str | None = None
    contact_angle: np.ndarray | None = None
    wheel_lateral: np.ndarray | None = None
    rail_lateral: np.ndarray | None = None
    rolling_radius: np.ndarray | None = None
    wheel_roll: np.ndarray | None = None
    roll_coefficient: np.ndarray | None = None
    contact_points: tuple[ContactPointRow, ...] = ()
    reference: ConicityCheck | None = None
    wheel_outline: np.ndarray | None = field(default=None, repr=False)
    rail_outline: np.ndarray | None = field(default=None, repr=False)
    notes: tuple[str, ...] = ()

    @property
    def from_table(self) -> bool:
        return self.contact_angle is None

    @property
    def tan_gamma_e_3mm(self) -> float:
        return float(self.standard.tan_gamma_e[0])

    @property
    def wavelength_3mm(self) -> float:
        return float(self.standard.wavelengths[0])

    def rows_at(self, step: float = 1.0e-3) -> list[dict]:
        """The tabulated rows whose y is a multiple of ``step`` (m), for a short table: y, delta r
        and, from profiles, the contact angles and the roll coefficient (SI)."""
        k = np.round(self.y / step)
        picked = np.flatnonzero(np.abs(self.y - k * step) < 1e-9)
        _, first = np.unique(k[picked], return_index=True)  # one row per y (a jump has two 0.1 um apart)
        rows = []
        for i in picked[first]:
            row = {"y": float(self.y[i]), "delta_r": float(self.delta_r[i])}
            if not self.from_table:
                row.update(contact_angle_left=float(self.contact_angle[0, i]),
                           contact_angle_right=float(self.contact_angle[1, i]),
                           roll_coefficient=float(self.roll_coefficient[i]))
            rows.append(row)
        return rows

    def document(self, case_name: str) -> dict:
        """What ``mechsim rail-contact --json`` prints: exactly case, conicity, delta_r, contact_points."""
        return {"case": case_name,
                "conicity": {"amplitudes_mm": (self.conicity.amplitudes * 1e3).tolist(),
                             "tan_gamma_e": [float(v) if math.isfinite(v) else None for v in self.conicity.tan_gamma_e]},
                "delta_r": {"y_mm": (self.y * 1e3).tolist(), "delta_r_mm": (self.delta_r * 1e3).tolist()},
                "contact_points": [p.to_dict() for p in self.contact_points]}

    def to_dict(self) -> dict:
        out = {"name": self.name, "source": self.source, "method": self.method,
               "inclination": self.inclination, "gauge_m": self.gauge, "roll": self.roll,
               "half_contact_distance_m": self.half_contact_distance, "nominal_radius_m": self.nominal_radius,
               "tan_gamma_e_3mm": self.tan_gamma_e_3mm, "klingel_wavelength_3mm_m": self.wavelength_3mm,
               "conicity": self.conicity.to_dict(),
               "delta_r": {"y_mm": self.y * 1e3, "delta_r_mm": self.delta_r * 1e3},
               "contact_points": [p.to_dict() for p in self.contact_points],
               "reference": None if self.reference is None else self.reference.to_dict(),
               "notes": list(self.notes)}
        if not self.from_table:
            out["contact_angle_rad"] = {"left": self.contact_angle[0], "right": self.contact_angle[1]}
            out["roll_rad"] = self.wheel_roll
            out["roll_coefficient"] = self.roll_coefficient
        return out

    def to_pandas(self):
        """Contact quantities vs lateral displacement (one row per tabulated y)."""
        import pandas as pd

        columns = {"y [m]": self.y, "delta_r [m]": self.delta_r}
        if not self.from_table:
            columns["roll [rad]"] = self.wheel_roll
            columns["roll_coefficient [-]"] = self.roll_coefficient
            for i, side in enumerate(("left", "right")):
                columns[f"{side}_contact_angle [rad]"] = self.contact_angle[i]
                columns[f"{side}_wheel_lateral [m]"] = self.wheel_lateral[i]
                columns[f"{side}_rail_lateral [m]"] = self.rail_lateral[i]
                columns[f"{side}_rolling_radius [m]"] = self.rolling_radius[i]
        return pd.DataFrame(columns)


@dataclass(frozen=True, eq=False)
class ContactGeometrySet:
    """The entries of ``analyses.contact_geometry`` by name, in the case's order."""

    entries: dict[str, ContactGeometryResult]

    def to_dict(self) -> dict:
        return {name: r.to_dict() for name, r in self.entries.items()}

    def failures(self) -> list[str]:
        """A reference tolerance band missed is a failed check (``mechsim run`` exits 1)."""
        out = []
        for name, r in self.entries.items():
            if r.reference is not None and r.reference.outside_amplitudes.size:
                out.append(f"contact geometry {name}: tan(gamma_e) outside the tolerance band of {r.reference.file} at "
                           + ", ".join(f"{a * 1e3:g}" for a in r.reference.outside_amplitudes) + " mm")
        return out

    def tables(self) -> dict:
        """Result tables for ``write_outputs``: per entry the contact table vs y, the conicity,
        the contact points and the reference comparison."""
        import pandas as pd

        out = {}
        for name, r in self.entries.items():
            out[f"contact_geometry_{name}"] = r.to_pandas()
            out[f"conicity_{name}"] = r.conicity.to_pandas()
            if r.contact_points:
                out[f"contact_points_{name}"] = pd.DataFrame([p.to_dict() for p in r.contact_points])
            if r.reference is not None:
                c = r.reference
                frame = {"amplitude [m]": c.amplitudes, "reference tan_gamma_e [-]": c.reference,
                         "computed tan_gamma_e [-]": c.computed}
                if c.inside is not None:
                    frame.update({"lower [-]": c.lower, "upper [-]": c.upper, "inside": c.inside})
                out[f"conicity_reference_{name}"] = pd.DataFrame(frame)
        return out

    def to_pandas(self):
        first = next(iter(self.entries.values()))
        return first.to_pandas()


# ----------------------------------------------------------------------------------------------
# the analysis
# ----------------------------------------------------------------------------------------------
def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    n = int(math.floor((hi - lo) / step + 1e-9))
    y = lo + step * np.arange(n + 1)
    if hi - y[-1] > 1e-12:
        y = np.append(y, hi)
    return np.round(y, 12)


def _outlines(model: RailContactModel, pair) -> tuple[np.ndarray, np.ndarray]:
    """Wheel profile and rail surface in one frame: lateral from the (left) tape circle of the
    centred wheelset, height above the top-of-rail plane with the axle at nominal height."""
    from .profiles import ProfileGraph

    wheel = model.wheel.graph
    yw = np.arange(wheel.y_min, wheel.y_max, 2.0e-4)
    wheel_outline = np.column_stack([yw, -wheel.z(yw)])
    placed = pair.left
    rail = ProfileGraph(placed.rail_y0, placed.rail_step, placed.rail_coef)
    q = np.arange(rail.y_min, rail.y_max, 2.0e-4)
    rail_outline = np.column_stack([q - placed.tape_position, -rail.z(q)])
    return wheel_outline, rail_outline


def _points(model: RailContactModel, pair, ys, roll) -> tuple[ContactPointRow, ...]:
    from .geometry import rigid_equilibrium

    rows = []
    for y in ys:
        state = rigid_equilibrium(pair, float(y), roll=roll)
        primary = {side: state.primary(side) for side in ("left", "right")}
        for p in sorted(state.points, key=lambda p: (p.side != "left", p.gap)):
            wheel = model.wheel.graph
            rows.append(ContactPointRow(
                y=float(y), side=p.side, touching=p is primary[p.side], gap=float(max(p.gap, 0.0)) if p is not primary[p.side] else 0.0,
                wheel_lateral=p.wheel_lateral, wheel_depth=float(wheel.z(p.wheel_lateral)), rail_lateral=p.rail_lateral,
                rail_vertical=p.rail_vertical, track_lateral=p.y, track_height=p.z, rolling_radius=p.rolling_radius,
                contact_angle=p.contact_angle))
    return tuple(rows)


def _compare(reference: dict, file: str, y, dr, method, e, r0) -> ConicityCheck:
    from .conicity import equivalent_conicity

    computed = equivalent_conicity(y, dr, reference["amplitudes"], method=method, half_contact_distance=e,
                                   nominal_radius=r0).tan_gamma_e
    return ConicityCheck(file, reference["amplitudes"], reference["tan_gamma_e"], reference["lower"], reference["upper"],
                         computed)


def contact_geometry(model: RailContactModel, entries, *, resolve=None) -> ContactGeometrySet:
    """Run ``analyses.contact_geometry`` (one entry or a tuple of them) on a rail_contact model.

    ``resolve(path)`` finds the reference files the entries name.
    """
    from .conicity import equivalent_conicity

    resolve = resolve or (lambda p: Path(p))
    e = model.wheelset.tape_circle_position
    r0 = model.wheelset.nominal_radius
    results = {}
    for name, entry in entry_names(entries):
        amplitudes = np.asarray(entry.amplitudes if entry.amplitudes is not None else DEFAULT_AMPLITUDES, dtype=float)
        notes = []
        extra = {}
        if model.from_table:
            y, dr = model.delta_r_y, model.delta_r
            source = f"delta r table {model.delta_r_source} ({len(y)} rows, y {y[0] * 1e3:g} .. {y[-1] * 1e3:g} mm)"
        else:
            inclination = parse_slope(entry.inclination if entry.inclination is not None else model.spec.inclination)
            gauge = entry.gauge if entry.gauge is not None else model.spec.gauge
            pair = model.pair(inclination, gauge)
            level = 0.0 if entry.roll == "level" else None
            from .tables import compute_contact_table

            table = compute_contact_table(pair, _grid(*entry.lateral_range, entry.lateral_step), reference_load=_TABLE_LOAD,
                                          roll=level)
            y, dr = table.grid, table.column("delta_r")
            sides = ("left", "right")
            extra = dict(
                inclination=inclination, gauge=gauge, roll=entry.roll,
                contact_angle=np.vstack([table.column(f"{s}0_contact_angle") for s in sides]),
                wheel_lateral=np.vstack([table.column(f"{s}0_wheel_lateral") for s in sides]),
                rail_lateral=np.vstack([table.column(f"{s}0_rail_lateral") for s in sides]),
                rolling_radius=np.vstack([table.column(f"{s}0_rolling_radius") for s in sides]),
                wheel_roll=table.column("roll"), roll_coefficient=table.column("roll_coefficient"),
                contact_points=_points(model, pair, entry.contact_points_at, level))
            extra["wheel_outline"], extra["rail_outline"] = _outlines(model, pair)
            wheel = model.wheel.name or "wheel"
            rail = model.rail.name or "rail"
            source = (f"{wheel} on {rail}, inclination {slope_text(inclination)}, gauge {gauge * 1e3:g} mm, flange-back "
                      f"spacing {model.wheelset.flange_back_spacing * 1e3:g} mm, r0 {r0 * 1e3:g} mm, roll {entry.roll}")
        conicity = equivalent_conicity(y, dr, amplitudes, method=entry.method, half_contact_distance=e, nominal_radius=r0)
        standard = equivalent_conicity(y, dr, [STANDARD_AMPLITUDE], method=entry.method, half_contact_distance=e,
                                       nominal_radius=r0)
        missing = amplitudes[~np.isfinite(conicity.tan_gamma_e)]
        if missing.size:
            notes.append(f"no equivalent conicity at {', '.join(f'{a * 1e3:g}' for a in missing)} mm: the oscillation "
                         f"leaves the delta r function's range y {y[0] * 1e3:g} .. {y[-1] * 1e3:g} mm (or delta r "
                         "does not change sign over it)")
        tg = conicity.tan_gamma_e
        if np.any(np.isfinite(tg) & (tg <= 0)):
            notes.append("tan(gamma_e) <= 0 at some amplitude: delta r does not grow with y there, so the wheelset has "
                         "no kinematic oscillation (no Klingel wavelength)")
        reference = None
        if entry.reference is not None:
            ref = read_reference(entry.reference, resolve(entry.reference.file))
            reference = _compare(ref, entry.reference.file, y, dr, entry.method, e, r0)
            outside = reference.outside_amplitudes
            if outside.size:
                notes.append(f"OUTSIDE the reference's tolerance band at {outside.size} of {int(reference.evaluated.sum())} "
                             f"amplitudes: {', '.join(f'{a * 1e3:g}' for a in outside)} mm")
            unevaluated = reference.amplitudes[~reference.evaluated]
            if unevaluated.size:
                notes.append(f"reference amplitudes not evaluated (beyond the delta r range): "
                             f"{', '.join(f'{a * 1e3:g}' for a in unevaluated)} mm")
        results[name] = ContactGeometryResult(name=name, source=source, method=entry.method, half_contact_distance=e,
                                              nominal_radius=r0, y=np.asarray(y), delta_r=np.asarray(dr),
                                              conicity=conicity, standard=standard, reference=reference,
                                              notes=tuple(notes), **extra)
    return ContactGeometrySet(results)
