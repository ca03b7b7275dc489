"""Measured data into one table of named signals in SI, on one time base starting at 0.

Sources: CSV (units in the header, ``position [mm]``), MATLAB .mat and NumPy .npz, CAN logs in
every format python-can reads (Vector ASC and BLF, PCAN TRC, candump ``-l`` .log, python-can CSV,
MF4 with asammdf) plus candump's console formats (through cantools' log parser), decoded with a
DBC/KCD/ARXML/SYM database through cantools -- or with a CANopen PDO mapping given in the case --
and MDF4 measurement channels (asammdf, optional).

Every failure is one :class:`~mechsim.errors.DataError` naming the file (and the line or frame
where that is known); nothing raw (``UnicodeDecodeError``, ``struct.error``, ``zlib.error``)
gets through. Plausibility is checked: timestamps increasing, no gaps (NaN) unless allowed, every
requested signal present, frame lengths as the database says.

Time zero is the first row or frame of the file (BLF stores absolute times, ASC relative ones:
both line up the same way).
"""

from __future__ import annotations

import contextlib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DataError
from ..units import Dimension, UnitError, format_dimension, unit_factor

from .formats import CAN_LOG_SUFFIXES, CAN_SUFFIXES, MEASUREMENT_SUFFIXES, TABLE_SUFFIXES  # noqa: F401 (re-exported)


@dataclass(frozen=True)
class Source:
    """Where a measured signal comes from and how it becomes SI: ``(raw * scale + offset) [unit]``."""

    name: str
    source: str
    unit: str | None = None
    scale: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class PdoEntry:
    name: str
    bits: int
    signed: bool = False
    scale: float = 1.0
    object: int | None = None
    subindex: int | None = None


@dataclass(frozen=True)
class Pdo:
    cob_id: int
    entries: tuple[PdoEntry, ...]
    name: str = ""


def pdo_mapping(specs) -> tuple[Pdo, ...]:
    """The PDOs of a case's ``measurement.pdo`` entries (anything with their attributes)."""
    return tuple(Pdo(p.cob_id, tuple(PdoEntry(e.name, e.bits, e.signed, e.scale, e.object, e.subindex) for e in p.entries), p.name)
                 for p in specs)


@dataclass(frozen=True, eq=False)
class Measurement:
    """Measured signals (SI) on ``time`` [s], which starts at 0 at the first row or frame."""

    file: str
    time: np.ndarray
    signals: dict[str, np.ndarray]
    dimensions: dict[str, Dimension | None]  # None: the file and the case give no unit (taken as SI)
    start_time: float
    frames: int = 0
    error_frames: int = 0
    skipped_frames: int = 0
    notes: tuple[str, ...] = field(default=())

    def unit(self, name: str) -> str:
        dimension = self.dimensions.get(name)
        return format_dimension(dimension) if dimension is not None else "SI"

    def to_pandas(self):
        import pandas as pd

        data = {"time [s]": self.time}
        data.update({f"{name} [{self.unit(name)}]": values for name, values in self.signals.items()})
        return pd.DataFrame(data).set_index("time [s]")


# largest magnitude of a measured value in SI (the bound of case-file numbers, mechsim.case.fields):
# beyond it the error metrics' squares overflow
MAX_VALUE = 1e60


def _si(values: np.ndarray, source: Source, header_unit: str | None, path, first_line: int = 0,
        what: str = "sample") -> tuple[np.ndarray, Dimension | None]:
    """Scaled, offset and converted to SI; the dimension when a unit is known (else None).

    The result is checked, not only the raw values: a raw 1e308 times a scale of 35 is no longer
    a number. ``first_line``: file line of sample 0 (text files), for the message."""
    unit = source.unit or header_unit
    factor, dimension = 1.0, None
    if unit:
        try:
            factor, dimension = unit_factor(unit)
        except UnitError as exc:
            raise DataError(path, f"signal {source.name!r}: {exc}") from None
    with np.errstate(over="ignore", invalid="ignore"):
        converted = (np.asarray(values, dtype=float) * source.scale + source.offset) * factor
        bad = np.nonzero(~(np.abs(converted) <= MAX_VALUE))[0]
    if bad.size:
        i = int(bad[0])
        how = f" with scale {source.scale:g}" + (f", offset {source.offset:g}" if source.offset else "") + (
            f" and unit {unit}" if unit else "")
        raise DataError(path, f"signal {source.name!r} ({source.source}): {what} {i + 1} is {float(values[i])!r} in the file, "
                              f"{converted[i]:g} in SI{how}: not a plausible measured value (|value| <= {MAX_VALUE:g})",
                        line=first_line + i if first_line else 0)
    return converted, dimension


def _check_time(time: np.ndarray, path, what: str = "row", first_line: int = 0) -> None:
    """Finite, strictly increasing; ``first_line`` is the file line of sample 0 (0: not a text file)."""
    def line(i: int) -> int:
        return first_line + i if first_line else 0

    if time.size < 2:
        raise DataError(path, "fewer than two samples")
    if not np.all(np.isfinite(time)):
        bad = int(np.nonzero(~np.isfinite(time))[0][0])
        raise DataError(path, f"time is not finite at {what} {bad + 1}", line=line(bad))
    steps = np.diff(time)
    if np.any(steps <= 0):
        bad = int(np.nonzero(steps <= 0)[0][0])
        raise DataError(path, f"time does not increase at {what} {bad + 2} ({time[bad]:.9g} s then {time[bad + 1]:.9g} s)",
                        line=line(bad + 1))


def _check_finite(name: str, values: np.ndarray, path, allow_gaps: bool, first_line: int = 2) -> np.ndarray:
    bad = np.nonzero(~np.isfinite(values))[0]
    if bad.size and not allow_gaps:
        raise DataError(path, f"signal {name!r} has a gap (no number) at row {bad[0] + 1}; set allow_gaps to interpolate over gaps",
                        line=int(bad[0]) + first_line)
    if bad.size:
        good = np.nonzero(np.isfinite(values))[0]
        if good.size < 2:
            raise DataError(path, f"signal {name!r} has fewer than two numbers")
        values = values.copy()
        values[bad] = np.interp(bad, good, values[good])
    return values


# --------------------------------------------------------------------------------- tables
def split_header(header: str) -> tuple[str, str | None]:
    """``"position [mm]"`` -> ("position", "mm"); also ``position (mm)`` and ``position/mm``."""
    text = str(header).strip()
    for opening, closing in (("[", "]"), ("(", ")")):
        if text.endswith(closing) and opening in text:
            start = text.rindex(opening)
            return text[:start].strip(), text[start + 1: -1].strip() or None
    return text, None


def read_table_measurement(path: Path, sources: list[Source], *, time: str | None = None, separator: str | None = None,
                           decimal: str = ".", allow_gaps: bool = False) -> Measurement:
    suffix = path.suffix.lower()
    if suffix in (".mat", ".npz"):
        from .tables import column, read_arrays

        arrays = read_arrays(path)
        time_name = time or next((k for k in ("t", "time", "Time") if k in arrays), None)
        if time_name is None:
            raise DataError(path, f"no time variable (name it with measurement.time; variables: {', '.join(sorted(arrays))})")
        t = column(arrays, time_name, path)
        _check_time(t, path, "sample")
        signals, units = {}, {}
        for s in sources:
            values = column(arrays, s.source, path)
            if values.shape != t.shape:
                raise DataError(path, f"{s.source!r} has {values.size} samples, the time {t.size}")
            signals[s.name], units[s.name] = _si(_check_finite(s.name, values, path, allow_gaps), s, None, path)
        return Measurement(str(path), t - t[0], signals, units, float(t[0]))
    import io

    import pandas as pd

    text = _csv_text(path)
    _check_csv_layout(text, path, separator, decimal)
    try:
        frame = pd.read_csv(io.StringIO(text), sep=separator if separator else None, decimal=decimal, engine="python",
                            skipinitialspace=True)
    except Exception as exc:  # pandas ParserError, EmptyDataError, csv.Error ...
        raise DataError(path, f"cannot read as CSV ({type(exc).__name__}): {str(exc).splitlines()[0] if str(exc) else ''}") from None
    columns = {}
    for header in frame.columns:
        base, unit = split_header(header)
        columns[base] = (header, unit)
        columns[str(header).strip()] = (header, unit)
    time_key = time or next((k for k in ("time", "t", "Time", "TIME") if k in columns), None)
    if time_key is None or time_key not in columns:
        raise DataError(path, f"no time column (name it with measurement.time; columns: {', '.join(map(str, frame.columns))})")
    header, time_unit = columns[time_key]
    t = pd.to_numeric(frame[header], errors="coerce").to_numpy(dtype=float)
    if time_unit:
        try:
            t = t * unit_factor(time_unit)[0]
        except UnitError as exc:
            raise DataError(path, f"time column: {exc}") from None
    bad = np.nonzero(~np.isfinite(t))[0]
    if bad.size:
        cell = str(frame[header].iloc[int(bad[0])])
        hint = ""
        if decimal == "." and re.fullmatch(r"\s*[+-]?\d*,\d+(?:[eE][+-]?\d+)?\s*", cell):
            hint = "; the file writes decimal commas: set measurement.decimal: ','"
        raise DataError(path, f"time column is not a number at row {bad[0] + 1} ({cell!r}){hint}", line=int(bad[0]) + 2)
    _check_time(t, path, first_line=2)
    signals, units = {}, {}
    for s in sources:
        if s.source not in columns:
            raise DataError(path, f"no column {s.source!r} for signal {s.name!r} (columns: {', '.join(map(str, frame.columns))})")
        header, unit = columns[s.source]
        values = pd.to_numeric(frame[header], errors="coerce").to_numpy(dtype=float)
        signals[s.name], units[s.name] = _si(_check_finite(s.name, values, path, allow_gaps), s, unit, path, first_line=2,
                                             what="row")
    return Measurement(str(path), t - t[0], signals, units, float(t[0]))


def _csv_text(path: Path) -> str:
    """The text of a CSV file: UTF-8 (a byte-order mark dropped: Excel writes one), else an error
    naming the line."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise DataError(path, f"cannot read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise DataError(path, f"not UTF-8 text (byte {exc.start}); save the file as UTF-8", line=line) from None
    if not text.strip():
        raise DataError(path, "the file is empty (no header, no rows)")
    return text


def _check_csv_layout(text: str, path: Path, separator: str | None, decimal: str) -> None:
    """A header without rows, and decimal commas among comma separators (which no reader can tell
    apart), each with what to do."""
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines()) if line.strip()]
    if len(lines) < 2:
        raise DataError(path, "the file has a header but no data rows", line=lines[0][0] if lines else 0)
    header_line, header = lines[0]
    row_line, row = lines[1]
    if separator in (None, ",") and header.count(",") and row.count(",") > header.count(","):
        looks_decimal = re.search(r"\d,\d", row) is not None
        if decimal == "," or (looks_decimal and separator is None and row.count(",") >= 2 * header.count(",") + 1):
            raise DataError(path, f"row {row_line - 1} has {row.count(',') + 1} comma-separated fields, the header "
                                  f"{header.count(',') + 1}: decimal commas between comma separators cannot be told apart; "
                                  "export the file with ';' as separator (and set measurement.decimal: ',')", line=row_line)


def library_says(library: str, exc: BaseException, limit: int = 160) -> str:
    """A reading library's own words, labelled as its and kept short (control bytes escaped)."""
    text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    text = text.encode("unicode_escape").decode("ascii") if any(ord(c) < 32 for c in text) else text
    if len(text) > limit:
        text = text[:limit] + "..."
    return f"{library}: {type(exc).__name__}: {text}" if text else f"{library}: {type(exc).__name__}"


@contextlib.contextmanager
def _asammdf_errors(path: Path):
    """asammdf logs what it cannot read (with a traceback, on its own stderr handler) and goes on
    with what it could: here those records are kept from the console and become one DataError."""
    import logging

    logger = logging.getLogger("asammdf")
    records: list[logging.LogRecord] = []

    class Keep(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record)

    saved = (logger.handlers[:], logger.propagate)
    keep = Keep(logging.ERROR)
    logger.handlers[:] = [keep]
    logger.propagate = False
    try:
        yield
    finally:
        logger.handlers[:], logger.propagate = saved
    if records:
        first = records[0].getMessage().splitlines()[0]
        reason = records[0].exc_info[1] if records[0].exc_info else None
        detail = f"{first}" + (f" {type(reason).__name__}: {reason}" if reason is not None else "")
        raise DataError(path, f"damaged MDF4 file (asammdf: {detail[:200]})")


# --------------------------------------------------------------------------------- CAN
@dataclass(frozen=True)
class CanFrame:
    """One frame of a CAN log, as read (time in the log's own clock, seconds)."""

    time: float
    arbitration_id: int
    is_extended_id: bool
    data: bytes
    is_error_frame: bool = False
    is_remote_frame: bool = False
    is_fd: bool = False


def iter_frames(path: Path):
    """Every frame of a CAN log (:class:`CanFrame`), errors as DataError naming the file and frame.

    python-can reads ASC, BLF, TRC, candump ``-l`` .log, its own CSV and MF4; candump's console
    formats (``  vcan0  0C8   [8]  F0 00 ...``, with or without a time in parentheses) go through
    cantools' log parser when python-can cannot read the file.
    """
    import can

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".mf4":
        try:
            import asammdf  # noqa: F401
        except ImportError:
            raise DataError(path, "reading MF4 needs asammdf: pip install 'mechsim[mdf]'") from None
    from can.io.player import MESSAGE_READERS

    reader_class = MESSAGE_READERS.get(suffix)
    if reader_class is None:
        raise DataError(path, f"python-can reads no {suffix!r} CAN logs ({' '.join(sorted(MESSAGE_READERS))})")
    binary = issubclass(reader_class, can.io.generic.BinaryIOMessageReader)
    count = 0
    guard = _asammdf_errors(path) if suffix == ".mf4" else contextlib.nullcontext()
    try:
        # our own handle, closed however the reader or the caller stops: python-can's readers
        # leave the file open when a damaged header makes their constructor raise. Text logs are
        # ASCII with comments in whatever code page the logger used: latin-1 reads every byte.
        with guard, open(path, "rb") if binary else open(path, encoding="latin-1", newline=None) as handle:
            reader = reader_class(handle)
            for message in reader:
                count += 1
                yield CanFrame(float(message.timestamp), int(message.arbitration_id), bool(message.is_extended_id),
                               bytes(message.data), bool(message.is_error_frame), bool(message.is_remote_frame), bool(message.is_fd))
        return
    except DataError:
        raise
    except Exception as first:  # python-can raises anything from ValueError to struct.error and zlib.error
        if suffix != ".log" or count:
            raise DataError(path, f"the CAN log is damaged here or is not a {suffix} log ({library_says('python-can', first)})",
                            frame=count + 1) from None
    from cantools.logreader import Parser

    try:
        with open(path, encoding="utf-8", errors="strict") as handle:
            for entry in Parser(handle):
                if entry is None:
                    continue
                count += 1
                stamp = entry.timestamp
                if stamp is None:
                    seconds = float(count)  # no times in the log: frame order only
                elif hasattr(stamp, "timestamp"):
                    seconds = stamp.timestamp()
                elif hasattr(stamp, "total_seconds"):
                    seconds = stamp.total_seconds()
                else:
                    seconds = float(stamp)
                yield CanFrame(seconds, int(entry.frame_id), entry.frame_id > 0x7FF, bytes(entry.data), is_fd=len(entry.data) > 8)
    except UnicodeDecodeError as exc:
        raise DataError(path, f"not a text CAN log (byte {exc.start})") from None
    except DataError:
        raise
    except Exception as exc:
        raise DataError(path, f"the CAN log is damaged here or is not a candump log ({library_says('cantools', exc)})",
                        frame=count + 1) from None
    if count == 0:
        raise DataError(path, "no CAN frames found (not a CAN log python-can or cantools can read)")


@dataclass(frozen=True)
class DecodedFrame:
    """A frame decoded with a database (``cantools decode`` in spirit): values, or why not."""

    index: int  # 1-based frame number in the log
    time: float
    arbitration_id: int
    message: str | None
    values: dict | None
    error: str | None = None


def decode_log(path: Path, database: Path) -> list[DecodedFrame]:
    """Every data frame of a CAN log decoded with a database; unknown ids and frames of the wrong
    length are kept with an error text instead of values (the importer rejects the latter)."""
    db = _load_database(Path(database))
    out = []
    with contextlib.closing(iter_frames(Path(path))) as frames:
        decoded = list(enumerate(frames, start=1))
    for index, frame in decoded:
        if frame.is_error_frame or frame.is_remote_frame:
            continue
        try:
            message = db.get_message_by_frame_id(frame.arbitration_id)
        except KeyError:
            out.append(DecodedFrame(index, frame.time, frame.arbitration_id, None, None,
                                    f"unknown frame id {frame.arbitration_id:#x}"))
            continue
        if len(frame.data) != message.length:
            out.append(DecodedFrame(index, frame.time, frame.arbitration_id, message.name, None,
                                    f"{len(frame.data)} bytes, the database says {message.length}"))
            continue
        try:
            values = message.decode(frame.data, decode_choices=True, scaling=True)
        except Exception as exc:  # cantools DecodeError and friends
            out.append(DecodedFrame(index, frame.time, frame.arbitration_id, message.name, None, f"cannot decode: {exc}"))
            continue
        out.append(DecodedFrame(index, frame.time, frame.arbitration_id, message.name,
                                {k: (str(v) if not isinstance(v, (int, float)) else v) for k, v in values.items()}))
    return out


def _console_error_frames(path: Path) -> int:
    """candump console logs mark error frames with the word ERROR (cantools skips those lines)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            return sum(1 for line in handle if line.split() and "ERROR" in line.split()[1:3])
    except OSError:
        return 0


def _load_database(path: Path):
    import cantools

    from .formats import file_problem

    problem = file_problem(path, "database file not found")
    if problem:
        raise DataError(path, problem.replace(f"{path} ", "").replace(f": {path}", ""))
    try:
        return cantools.database.load_file(str(path), strict=False)
    except Exception as exc:  # cantools raises ParseError, UnsupportedDatabaseFormatError, ...
        raise DataError(path, f"cannot read the CAN database ({library_says('cantools', exc)})") from None


MERGE_METHODS = ("previous", "linear", "nearest")


def _merge(base: np.ndarray, times: np.ndarray, values: np.ndarray, method: str) -> np.ndarray:
    """A message's values at the base times: the last value received (previous), linear
    between frames, or the nearest frame. Before a message's first frame its first value."""
    if times.size == 1:
        return np.full(base.shape, values[0])
    if method == "linear":
        return np.interp(base, times, values)
    if method == "previous":
        index = np.searchsorted(times, base, side="right") - 1
        return values[np.clip(index, 0, times.size - 1)]
    right = np.clip(np.searchsorted(times, base), 1, times.size - 1)
    left = right - 1
    nearer_left = (base - times[left]) <= (times[right] - base)
    return values[np.where(nearer_left, left, right)]


def blf_truncation(path: Path) -> str | None:
    """Whether a BLF log is shorter than its header says, in words (None: complete, or a header
    that gives no size, as a logger that never closed its file leaves it).

    A BLF file header holds the file's size and its object count, written when the logger closes
    the file; a copy cut short (a full disk, an interrupted transfer) keeps the header."""
    import os

    from can.io.blf import FILE_HEADER_STRUCT

    try:
        with open(path, "rb") as handle:
            data = handle.read(FILE_HEADER_STRUCT.size)
        size = os.path.getsize(path)
    except OSError:
        return None
    if len(data) < FILE_HEADER_STRUCT.size:
        return None  # too short to hold a header: the reader says what is wrong
    header = FILE_HEADER_STRUCT.unpack(data)
    if header[0] != b"LOGG" or header[10] <= size:
        return None
    return (f"the BLF header announces {header[10]} bytes and {header[12]} objects, the file has {size} bytes "
            f"({100 * size / header[10]:.1f} %): the log is truncated")


def read_can_measurement(path: Path, sources: list[Source], *, database: Path | None = None, pdos: tuple[Pdo, ...] = (),
                         time_base: str | None = None, merge: str = "previous", allow_truncated: bool = False) -> Measurement:
    """Decode the requested ``MESSAGE.signal`` sources; each message's own times, then one base:
    the frames of ``time_base``'s message, other messages merged onto it by ``merge``.

    A truncated BLF log is an error unless ``allow_truncated``; then a note names the fraction read."""
    if merge not in MERGE_METHODS:
        raise ValueError(f"merge must be one of {MERGE_METHODS}")
    truncated = blf_truncation(path) if path.suffix.lower() == ".blf" else None
    if truncated and not allow_truncated:
        raise DataError(path, f"{truncated}; set measurement.allow_truncated: true to compare what it holds")
    if database is None and not pdos:
        raise DataError(path, "a CAN log needs a database (measurement.dbc) or a PDO mapping (measurement.pdo)")
    db = _load_database(database) if database is not None else None
    # which frame ids carry which requested sources
    wanted: dict[tuple[int, bool], dict] = {}
    database_units: dict[str, str | None] = {}
    for s in sources:
        message_name, _, signal_name = s.source.rpartition(".")
        if db is not None:
            try:
                message = db.get_message_by_name(message_name) if message_name else None
            except KeyError:
                message = None
            if message is None:
                names = ", ".join(m.name for m in db.messages[:20])
                raise DataError(database, f"signal {s.name!r}: no message {message_name!r} in the database (messages: {names})")
            if signal_name not in {sig.name for sig in message.signals}:
                raise DataError(database, f"message {message_name!r} has no signal {signal_name!r} "
                                          f"(signals: {', '.join(sig.name for sig in message.signals)})")
            key = (message.frame_id, message.is_extended_frame)
            entry = wanted.setdefault(key, {"message": message, "kind": "dbc", "sources": [], "name": message.name})
            database_units[s.name] = next(sig.unit for sig in message.signals if sig.name == signal_name) or None
        else:
            pdo = next((p for p in pdos if (p.name or f"PDO_{p.cob_id:#x}") == message_name or (not message_name and
                        any(e.name == signal_name for e in p.entries))), None)
            if pdo is None or signal_name not in {e.name for e in pdo.entries}:
                raise DataError(path, f"signal {s.name!r}: {s.source!r} is in no PDO of the mapping")
            key = (pdo.cob_id, False)
            entry = wanted.setdefault(key, {"pdo": pdo, "kind": "pdo", "sources": [], "name": pdo.name or f"PDO_{pdo.cob_id:#x}"})
        entry["sources"].append((s, signal_name))
    series = {s.name: ([], []) for s in sources}
    first_time = None
    last_time = -math.inf
    frames = errors = skipped = 0
    try:
        with contextlib.closing(iter_frames(path)) as frame_source:
            for index, frame in enumerate(frame_source, start=1):
                stamp, frame_id, extended, data = frame.time, frame.arbitration_id, frame.is_extended_id, frame.data
                is_error, is_remote = frame.is_error_frame, frame.is_remote_frame
                frames += 1
                if first_time is None:
                    first_time = stamp
                if not math.isfinite(stamp):
                    raise DataError(path, "timestamp is not a number", frame=index)
                if stamp < last_time:
                    raise DataError(path, f"timestamp goes back in time ({last_time:.6f} s then {stamp:.6f} s)", frame=index)
                last_time = stamp
                if is_error:
                    errors += 1
                    continue
                entry = wanted.get((frame_id, extended)) or wanted.get((frame_id, not extended))
                if entry is None or is_remote:
                    skipped += 1
                    continue
                if entry["kind"] == "dbc":
                    message = entry["message"]
                    if len(data) != message.length:
                        raise DataError(path, f"frame of {message.name} (id {frame_id:#x}) has {len(data)} bytes, the database "
                                              f"says {message.length}", frame=index)
                    try:
                        decoded = message.decode(data, decode_choices=False, scaling=True)
                    except Exception as exc:  # cantools DecodeError and friends
                        raise DataError(path, f"cannot decode {message.name} with the database "
                                              f"({library_says('cantools', exc)})", frame=index) from None
                else:
                    decoded = _decode_pdo(entry["pdo"], data, path, index)
                for s, signal_name in entry["sources"]:
                    if signal_name in decoded:  # a multiplexed signal is only in some frames
                        value = decoded[signal_name]
                        if isinstance(value, (int, float, np.integer, np.floating)):
                            series[s.name][0].append(stamp)
                            series[s.name][1].append(float(value))
    except DataError:
        raise
    except Exception as exc:
        raise DataError(path, f"the CAN log is damaged here ({library_says('python-can', exc)})", frame=frames + 1) from None
    if path.suffix.lower() == ".log":
        errors = max(errors, _console_error_frames(path))
    if first_time is None:
        raise DataError(path, "the log has no frames")
    for name, (times, _) in series.items():
        if not times:
            message = next(e["name"] for e in wanted.values() if any(s.name == name for s, _ in e["sources"]))
            raise DataError(path, f"signal {name!r} never appears in the log (no frame of {message})")
    # one time base: the frames of the chosen (default: the first) signal's message
    base_name = time_base or sources[0].name
    if base_name not in series:
        raise DataError(path, f"time_base {base_name!r} is not one of the signals")
    notes: list[str] = []
    base = np.asarray(series[base_name][0]) - first_time
    if base.size >= 2 and np.any(np.diff(base) <= 0):
        # several frames of one message at the same instant: keep the last of each instant
        keep = np.concatenate((np.diff(base) > 0, [True]))
        base = base[keep]
    if base.size < 2:
        raise DataError(path, f"signal {base_name!r} has fewer than two frames")
    signals, units = {}, {}
    for s in sources:
        times = np.asarray(series[s.name][0]) - first_time
        values = np.asarray(series[s.name][1])
        if times.size >= 2:
            keep = np.concatenate((np.diff(times) > 0, [True]))
            times, values = times[keep], values[keep]
        resampled = values if s.name == base_name and times.size == base.size else _merge(base, times, values, merge)
        unit = database_units.get(s.name)
        if s.unit is None and unit is not None:
            try:
                unit_factor(unit)
            except UnitError:
                notes.append(f"signal {s.name!r}: the database unit {unit!r} is not one mechsim reads; taken as SI")
                unit = None
        signals[s.name], units[s.name] = _si(resampled, s, unit, path)
    if truncated:
        notes.append(f"{truncated}; compared the {frames} frames it holds (allow_truncated)")
    if errors:
        notes.append(f"{errors} error frame(s) skipped")
    if skipped:
        notes.append(f"{skipped} frame(s) of other messages skipped")
    return Measurement(str(path), base, signals, units, float(first_time), frames, errors, skipped, tuple(notes))


def _decode_pdo(pdo: Pdo, data: bytes, path, index: int) -> dict[str, float]:
    """CANopen PDO: mapped objects packed little-endian in mapping order (CiA 301)."""
    total = sum(e.bits for e in pdo.entries)
    if len(data) * 8 < total:
        raise DataError(path, f"PDO {pdo.cob_id:#x} has {len(data)} bytes, its mapping needs {math.ceil(total / 8)}", frame=index)
    raw = int.from_bytes(data, "little")
    out, position = {}, 0
    for e in pdo.entries:
        value = (raw >> position) & ((1 << e.bits) - 1)
        if e.signed and value >= 1 << (e.bits - 1):
            value -= 1 << e.bits
        out[e.name] = value * e.scale
        position += e.bits
    return out


# --------------------------------------------------------------------------------- MDF4 channels
def _read_mdf(path: Path, read):
    """``read(mdf)`` on an MDF4 file; everything asammdf says or raises becomes one DataError."""
    try:
        from asammdf import MDF
    except ImportError:
        raise DataError(path, "reading MDF4 channels needs asammdf: pip install asammdf") from None
    failure = None
    with _asammdf_finalizers() as finalizers:
        try:
            with _asammdf_errors(path):
                mdf = MDF(str(path))
                try:
                    return read(mdf)
                finally:
                    mdf.close()
        except DataError as error:
            failure = error
        except Exception as exc:
            failure = DataError(path, f"damaged or not an MDF4 file ({library_says('asammdf', exc)})")
        # drop asammdf's exception (its traceback holds the half-built MDF object) before the
        # finalizers run, so that they run here and not when the error reaches the console
        failure.__context__ = failure.__cause__ = None
        finalizers.failed = True
    raise failure.with_traceback(None)


class _asammdf_finalizers(contextlib.AbstractContextManager):
    """After a failed open, asammdf's half-built MDF object prints a traceback when it is collected
    (``MDF4.__del__`` closes a file attribute its constructor never set: "Exception ignored in
    ... AttributeError"; found by the fuzzing). Such objects are collected on leaving this block
    when ``failed`` is set, and what their finalizers raise is dropped; other objects' unraisable
    errors still reach the hook that was installed."""

    failed = False

    def __enter__(self):
        import sys

        self.previous = sys.unraisablehook

        def hook(unraisable, previous=self.previous):
            if not getattr(unraisable.object, "__module__", "").startswith("asammdf"):
                previous(unraisable)

        sys.unraisablehook = hook
        return self

    def __exit__(self, *exc) -> None:
        import gc
        import sys

        try:
            if self.failed:
                gc.collect()  # frames and exceptions form cycles: the collector, not reference counts
        finally:
            sys.unraisablehook = self.previous


def read_mdf_measurement(path: Path, sources: list[Source], *, allow_gaps: bool = False) -> Measurement:
    channels = _read_mdf(path, lambda mdf: {s.name: mdf.get(s.source) for s in sources})
    first = channels[sources[0].name]
    base = np.asarray(first.timestamps, dtype=float)
    _check_time(base, path, "sample")
    signals, units = {}, {}
    for s in sources:
        channel = channels[s.name]
        values = np.interp(base, np.asarray(channel.timestamps, float), np.asarray(channel.samples, float))
        signals[s.name], units[s.name] = _si(_check_finite(s.name, values, path, allow_gaps), s, channel.unit or None, path)
    return Measurement(str(path), base - base[0], signals, units, float(base[0]))


@dataclass(frozen=True)
class Header:
    """What a measurement file offers, read without its data: source name -> unit (None: the
    file gives none), what a source is called in it, and the file line of a CSV header."""

    names: dict[str, str | None]
    kind: str  # column | variable | signal | entry | channel
    line: int = 0
    notes: tuple[str, ...] = ()


def read_header(path: str | Path, *, database: str | Path | None = None, pdos: tuple[Pdo, ...] = (),
                separator: str | None = None, decimal: str = ".", allow_truncated: bool = False) -> Header:
    """The names (and units) a measurement file offers, for ``mechsim validate``: CSV header
    columns, .mat/.npz variables, the database's ``MESSAGE.signal`` names (or the PDO mapping's)
    for CAN logs, MDF4 channel names. A truncated BLF log is reported here too.

    Raises DataError when even the header cannot be read."""
    from .formats import file_problem

    path = Path(path)
    problem = file_problem(path)
    if problem:
        raise DataError(path, problem.replace(f"{path} ", "").replace(f": {path}", ""))
    suffix = path.suffix.lower()
    if suffix in CAN_SUFFIXES or (suffix == ".csv" and (database is not None or pdos)):
        if suffix == ".blf" and not allow_truncated:
            truncated = blf_truncation(path)
            if truncated:
                raise DataError(path, f"{truncated}; set measurement.allow_truncated: true to compare what it holds")
        if database is not None:
            db = _load_database(Path(database))
            return Header({f"{m.name}.{sig.name}": sig.unit or None for m in db.messages for sig in m.signals}, "signal")
        if pdos:
            names: dict[str, str | None] = {}
            for pdo in pdos:
                for e in pdo.entries:
                    names[f"{pdo.name or f'PDO_{pdo.cob_id:#x}'}.{e.name}"] = None
                    names.setdefault(e.name, None)
            return Header(names, "entry")
        if suffix == ".mf4":
            return Header(_read_mdf(path, lambda mdf: {name: None for name in mdf.channels_db}), "channel")
        raise DataError(path, "a CAN log needs a database (measurement.dbc) or a PDO mapping (measurement.pdo)")
    if suffix in (".mat", ".npz"):
        try:
            if suffix == ".mat":
                import scipy.io

                names = {name: None for name, _, _ in scipy.io.whosmat(str(path))}
            else:
                with open(path, "rb") as handle, np.load(handle, allow_pickle=False) as data:
                    names = {name: None for name in data.files}
        except Exception as exc:  # damaged archives: OSError, BadZipFile, ValueError, NotImplementedError (v7.3) ...
            kind = "MATLAB .mat" if suffix == ".mat" else "NumPy .npz"
            raise DataError(path, f"damaged or not a {kind} file ({library_says('scipy' if suffix == '.mat' else 'numpy', exc)})") from None
        return Header(names, "variable")
    import io

    import pandas as pd

    text = _csv_text(path)
    _check_csv_layout(text, path, separator, decimal)
    lines = text.splitlines()
    first = next(i for i, line in enumerate(lines) if line.strip())
    try:
        frame = pd.read_csv(io.StringIO("\n".join(lines[first: first + 3])), sep=separator if separator else None,
                            decimal=decimal, engine="python", skipinitialspace=True, nrows=0)
    except Exception as exc:
        raise DataError(path, f"cannot read the CSV header ({library_says('pandas', exc)})", line=first + 1) from None
    names = {}
    for header in frame.columns:
        base, unit = split_header(header)
        names[base] = unit
        names[str(header).strip()] = unit
    return Header(names, "column", first + 1)


def read_measurement(path: str | Path, sources: list[Source], *, database: str | Path | None = None, pdos: tuple[Pdo, ...] = (),
                     time: str | None = None, separator: str | None = None, decimal: str = ".", allow_gaps: bool = False,
                     time_base: str | None = None, merge: str = "previous", allow_truncated: bool = False) -> Measurement:
    """Read any supported measurement file; see the module docstring."""
    from .formats import file_problem

    path = Path(path)
    problem = file_problem(path)
    if problem:
        raise DataError(path, problem.replace(f"{path} ", "").replace(f": {path}", ""))
    if not sources:
        raise DataError(path, "no signals requested from the measurement")
    suffix = path.suffix.lower()
    if suffix in CAN_SUFFIXES or (suffix == ".csv" and (database is not None or pdos)):
        if suffix == ".mf4" and database is None and not pdos:
            return read_mdf_measurement(path, sources, allow_gaps=allow_gaps)
        return read_can_measurement(path, sources, database=Path(database) if database else None, pdos=pdos, time_base=time_base,
                                    merge=merge, allow_truncated=allow_truncated)
    if suffix in TABLE_SUFFIXES:
        return read_table_measurement(path, sources, time=time, separator=separator, decimal=decimal, allow_gaps=allow_gaps)
    raise DataError(path, f"unsupported measurement file type {suffix!r} ({' '.join(MEASUREMENT_SUFFIXES)})")
