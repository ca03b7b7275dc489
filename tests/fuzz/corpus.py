"""Seeded mutations of the bundled cases and of measurement files of every supported format.

Each input is made from a seed and an index alone, so a failing input is rebuilt from the two
numbers in the failure message (``python -m tests.fuzz.campaign --only case:1234``).

Case mutations work on the YAML data (key deletion, duplication, swap and rename; values
replaced by null, 0, negative numbers, NaN, inf, 1e308, text, lists, mappings, wrong units,
deep nesting; names swapped for other or unknown names) and on the text (truncation, non-UTF-8
bytes, duplicate keys, aliases and alias bombs, tabs, a BOM, ``!!python`` tags, several
documents). Measurement mutations are byte-level (truncation, flips, splices, zeroed runs,
repeats) and semantic (arrays cut short, non-finite or absurd samples, time running backwards,
columns renamed or missing, comma decimals, empty files, frames dropped or reordered).
"""

from __future__ import annotations

import copy
import io
import math
import random
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases"
DATA = CASES / "data"

CASE_FILES = tuple(sorted(p.name for p in CASES.glob("*.yaml")))


class CaseLoader(yaml.SafeLoader):
    """YAML 1.2 core-schema numbers (``1e-6`` is a float), as mechsim reads case files."""


CaseLoader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:float"]
                                      for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
CaseLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
    list("-+0123456789."),
)


@dataclass(frozen=True)
class Input:
    """One mutated file: what it came from, what was done, its bytes."""

    kind: str  # "case" or "measurement"
    index: int
    base: str  # the bundled case (or measurement file) it was made from
    mutation: str  # what was done, in words
    data: bytes
    suffix: str  # file name suffix (.yaml, .csv, .blf ...)
    case_text: str | None = None  # measurement inputs: the case that reads the file
    samples: int | None = None  # measurement inputs: samples a complete file of this kind holds


# --------------------------------------------------------------------------------- case files
WRONG_UNITS = ("5 kg", "3 V", "2 rad/s", "1 N*m", "0.5 m", "7 s", "4 A", "9 Hz", "3 N/m", "2 ohm", "1 kg*m^2", "8 N*s/m",
               "6 mH", "2 W", "1 %")
ODD_TEXT = ("", " ", "x", "ground", "../../escaped", "/etc", "/dev/zero", "..", ".", "a/b", "nul\x00l", "ö", "1e400",
            "12 furlongs", "5 mm mm", "-", "5 kg*", "NaN m", "inf s", "0x10", "yes", "True")
SPECIAL_NUMBERS = (0, -1, -1.0e-9, 1.0e308, -1.0e308, 1.0e-308, 1.0e300, 1.0e-300, 10**30, 2**63, math.nan, math.inf, -math.inf,
                   0.5, 1, 3.0e9, 1.0e12, 7)


def _paths(node, prefix=()):
    """Every (path, value) in the data, containers included."""
    yield prefix, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, prefix + (i,))


def _get(data, path):
    for key in path:
        data = data[key]
    return data


def _set(data, path, value):
    _get(data, path[:-1])[path[-1]] = value


def _names(data) -> list[str]:
    return sorted({v for p, v in _paths(data) if p and p[-1] == "name" and isinstance(v, str)})


def _times(value, factor: float):
    """A number or '<number> <unit>' times ``factor`` (the unit kept); booleans negated."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        return value * factor
    match = re.match(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*)$", str(value))
    if not match:
        return value
    return f"{float(match.group(1)) * factor!r} {match.group(2)}".strip()


def _scale_quantity(value, rng: random.Random):
    """Scaled by an absurd power of ten, negated or zeroed."""
    return _times(value, rng.choice((1e-300, 1e-30, 1e-9, -1.0, 1e9, 1e30, 1e300, 0.0)))


def _soften(value, rng: random.Random):
    """A plausible change of a number: most such cases stay valid and go on to the analyses,
    where the numerics are."""
    return value if isinstance(value, bool) else _times(value, rng.choice((0.01, 0.1, 0.5, 0.9, 1.1, 2.0, 10.0, 100.0, -1.0)))


# keys that set how much work a run is: a plausible change of these makes a longer run, not a
# defect (their absurd values still come from the other mutations, and must be refused)
SIZE_KEYS = ("duration", "sample_time", "output_step", "substeps", "points", "modes", "order", "delay", "f0", "f1",
             "speed_step", "tolerance", "step", "transition", "straight", "settle")


def _numeric(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)) or (
        isinstance(value, str) and re.match(r"^\s*[+-]?(\d|\.\d)", value) is not None)


def _mutate_value(data, path, rng: random.Random) -> str:
    value = _get(data, path)
    where = ".".join(map(str, path)) or "(document)"
    if not path:
        return "no-op"
    choice = rng.random()
    if choice < 0.16:
        parent = _get(data, path[:-1])
        if isinstance(parent, dict):
            del parent[path[-1]]
        else:
            del parent[path[-1]]
        return f"delete {where}"
    if choice < 0.42:
        new = rng.choice(SPECIAL_NUMBERS + (None, None, True))
        _set(data, path, new)
        return f"{where} = {new!r}"
    if choice < 0.55 and (isinstance(value, (int, float, str)) and not isinstance(value, bool)):
        new = _scale_quantity(value, rng)
        _set(data, path, new)
        return f"{where} scaled to {new!r}"
    if choice < 0.67:
        number = rng.choice(("1", "2.5", "-3", "1e308", "0"))
        new = f"{number} {rng.choice(WRONG_UNITS).split()[1]}"
        _set(data, path, new)
        return f"{where} = {new!r} (unit)"
    if choice < 0.77:
        names = _names(data)
        new = rng.choice(ODD_TEXT + tuple(names)) if names else rng.choice(ODD_TEXT)
        _set(data, path, new)
        return f"{where} = {new!r}"
    if choice < 0.84:
        new = rng.choice(([], [value, value], [value], {}, {"x": value}, [[value]]))
        _set(data, path, new)
        return f"{where} = {new!r}"
    if choice < 0.88:
        new = value
        for _ in range(rng.choice((3, 70))):
            new = [new]
        _set(data, path, new)
        return f"{where} nested deep"
    if choice < 0.94:
        parent = _get(data, path[:-1])
        if isinstance(parent, dict) and len(parent) > 1:
            other = rng.choice([k for k in parent if k != path[-1]])
            parent[path[-1]], parent[other] = parent[other], parent[path[-1]]
            return f"swap {where} and {other}"
        if isinstance(parent, list) and len(parent) > 1:
            parent.append(copy.deepcopy(value))
            return f"duplicate item {where}"
        return "no-op"
    parent = _get(data, path[:-1])
    if isinstance(parent, dict):
        key = path[-1]
        typo = key[:-1] if len(key) > 2 and rng.random() < 0.5 else key + "s"
        parent[typo] = parent.pop(key)
        return f"rename {where} to {typo}"
    return "no-op"


def _dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=4096, default_flow_style=None)


def _text_mutation(text: str, rng: random.Random) -> tuple[str, bytes]:
    raw = text.encode("utf-8")
    lines = text.splitlines(keepends=True)
    kind = rng.choice(("truncate", "non-utf8", "duplicate-key", "alias", "alias-bomb", "tab", "bom", "python-tag",
                       "two-documents", "crlf", "empty", "comment-only", "long-line", "deep-flow", "anchor-merge"))
    if kind == "truncate":
        return kind, raw[: rng.randrange(0, max(1, len(raw)))]
    if kind == "non-utf8":
        at = rng.randrange(0, max(1, len(raw)))
        return kind, raw[:at] + rng.choice((b"\xff\xfe", b"\xc3", b"\x80\x81", b"\xe9t\xe9")) + raw[at:]
    if kind == "duplicate-key":
        keyed = [i for i, line in enumerate(lines) if re.match(r"^\s*[A-Za-z_]+:", line)]
        if keyed:
            i = rng.choice(keyed)
            lines.insert(i + 1, lines[i] if lines[i].endswith("\n") else lines[i] + "\n")
        return kind, "".join(lines).encode()
    if kind == "alias":
        return kind, ("base: &b {mass: 1.0}\n" + text + ("\n" if not text.endswith("\n") else "") + "extra: *b\n").encode()
    if kind == "alias-bomb":
        bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
            f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))
        return kind, (bomb + text).encode()
    if kind == "tab":
        at = rng.randrange(0, max(1, len(lines)))
        lines[at] = "\t" + lines[at]
        return kind, "".join(lines).encode()
    if kind == "bom":
        return kind, b"\xef\xbb\xbf" + raw
    if kind == "python-tag":
        return kind, text.replace("model:", "model: !!python/object/apply:os.system ['true']\n_model:", 1).encode()
    if kind == "two-documents":
        return kind, (text + "\n---\n" + text).encode()
    if kind == "crlf":
        return kind, text.replace("\n", "\r\n").encode()
    if kind == "empty":
        return kind, b""
    if kind == "comment-only":
        return kind, b"# nothing here\n"
    if kind == "long-line":
        return kind, (text + "\ndescription2: " + "x" * 200_000 + "\n").encode()
    if kind == "deep-flow":
        return kind, (text + "\nextra: " + "[" * 5000 + "]" * 5000 + "\n").encode()
    return kind, ("defaults: &d {damping: 1.0}\n" + text.replace("{between:", "{<<: *d, between:", 1)).encode()


def case_input(seed: int, index: int) -> Input:
    """The ``index``-th mutated case of a campaign with ``seed``."""
    rng = random.Random(f"{seed}:case:{index}")
    base = CASE_FILES[index % len(CASE_FILES)]
    text = (CASES / base).read_text(encoding="utf-8")
    if rng.random() < 0.18:
        kind, data = _text_mutation(text, rng)
        return Input("case", index, base, f"text: {kind}", data, ".yaml")
    tree = yaml.load(text, Loader=CaseLoader)
    done: list[str] = []
    if rng.random() < 0.35:  # plausible changes of the numbers: most stay valid and reach the analyses
        numbers = [p for p, v in _paths(tree) if p and p[0] != "description" and _numeric(v) and p[-1] not in SIZE_KEYS]
        if numbers:
            for path in rng.sample(numbers, min(len(numbers), rng.choice((1, 1, 2, 3)))):
                _set(tree, path, _soften(_get(tree, path), rng))
                done.append(f"{'.'.join(map(str, path))} changed to {_get(tree, path)!r}")
            return Input("case", index, base, "; ".join(done), _dump(tree).encode("utf-8"), ".yaml")
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        paths = [p for p, _ in _paths(tree) if p and p[0] != "description"]
        # bias to leaves deep in the model and the analyses, where the physics is
        weights = [1 + len(p) for p in paths]
        path = rng.choices(paths, weights=weights)[0]
        done.append(_mutate_value(tree, path, rng))
    try:
        out = _dump(tree)
    except (RecursionError, yaml.YAMLError) as exc:  # a structure yaml cannot write: use the text mutation
        kind, data = _text_mutation(text, rng)
        return Input("case", index, base, f"text: {kind} ({type(exc).__name__} writing {done})", data, ".yaml")
    return Input("case", index, base, "; ".join(done), out.encode("utf-8"), ".yaml")


# --------------------------------------------------------------------------------- measurements
_MEASUREMENT_KINDS = ("mat", "npz", "csv", "blf", "asc", "trc", "candump", "mf4", "mdf_channels", "dbc")
EMPS_SAMPLES = 24841


@dataclass(frozen=True)
class _Record:
    t: np.ndarray
    qm: np.ndarray
    qg: np.ndarray
    vir: np.ndarray


_RECORD: list[_Record] = []


def _record() -> _Record:
    if not _RECORD:
        import scipy.io

        data = scipy.io.loadmat(DATA / "DATA_EMPS.mat")
        _RECORD.append(_Record(*(np.asarray(data[k], dtype=float).ravel() for k in ("t", "qm", "qg", "vir"))))
    return _RECORD[0]


def _case_for(file_name: str, kind: str, extra: str = "") -> str:
    """emps.yaml (or emps_can.yaml for CAN logs) reading the measurement from ``file_name``."""
    if kind in ("blf", "asc", "trc", "candump", "mf4", "dbc"):
        text = (CASES / "emps_can.yaml").read_text(encoding="utf-8")
        text = text.replace("file: data/emps_reencoded_from_measurements.blf", f"file: {file_name}")
        if kind == "dbc":
            text = text.replace("file: " + file_name, "file: data/emps_reencoded_from_measurements.blf").replace(
                "dbc: data/emps_drive.dbc", f"dbc: {file_name}")
        return text + extra
    text = (CASES / "emps.yaml").read_text(encoding="utf-8")
    text = text.replace("  file: data/DATA_EMPS.mat\n  time: t\n", f"  file: {file_name}\n  time: t\n")
    if kind == "csv":
        text = (text.replace("  time: t\n", "  time: time\n", 1).replace("{source: qm, unit: m", "{source: position, unit: m")
                .replace("{source: vir,", "{source: vir,"))
    if kind == "mdf_channels":
        text = text.replace("  time: t\n", "", 1)
    return text + extra


def _byte_mutation(original: bytes, rng: random.Random, other: bytes) -> tuple[str, bytes]:
    n = len(original)
    kind = rng.choice(("truncate", "truncate-late", "flip", "splice", "zero", "repeat", "drop-block"))
    if kind == "truncate":
        return kind, original[: rng.randrange(0, n)]
    if kind == "truncate-late":  # a capture that stopped near its end (issue 18 item 5)
        return kind, original[: int(n * rng.uniform(0.5, 0.999))]
    if kind == "flip":
        data = bytearray(original)
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(n)] ^= 1 << rng.randrange(8)
        return kind, bytes(data)
    if kind == "splice":
        cut, start = rng.randrange(n), rng.randrange(len(other))
        return kind, original[:cut] + other[start: start + rng.randint(1, 400)] + original[cut + rng.randint(0, 50):]
    if kind == "zero":
        start = rng.randrange(n)
        return kind, original[:start] + bytes(rng.randint(1, 64)) + original[start + 64:]
    if kind == "repeat":
        start = rng.randrange(n)
        return kind, original[:start] + original[start: start + rng.randint(1, 200)] * rng.randint(2, 5) + original[start:]
    start = rng.randrange(n)
    return kind, original[:start] + original[start + rng.randint(1, n // 4 + 1):]


def _arrays_mutation(arrays: dict[str, np.ndarray], rng: random.Random) -> str:
    """Semantic damage to the record's arrays (t, qm, qg, vir) in place; returns what was done."""
    n = arrays["t"].size
    name = rng.choice(["qm", "vir", "t"])
    kind = rng.choice(("cut", "cut-one", "nonfinite", "absurd", "backwards", "repeat-time", "constant", "shift", "length",
                       "dtype", "shape", "empty", "missing", "complex", "text", "single"))
    if kind == "cut":
        keep = int(n * rng.uniform(0.3, 0.99))
        for key in arrays:
            arrays[key] = arrays[key][:keep]
        return f"all arrays cut to {keep} of {n} samples"
    if kind == "cut-one":
        arrays[name] = arrays[name][: int(n * rng.uniform(0.1, 0.99))]
        return f"{name} cut short"
    if kind == "nonfinite":
        at = rng.randrange(n)
        arrays[name] = arrays[name].astype(float).copy()
        arrays[name][at] = rng.choice((math.nan, math.inf, -math.inf))
        return f"{name}[{at}] not finite"
    if kind == "absurd":
        at = rng.randrange(n)
        arrays[name] = arrays[name].astype(float).copy()
        arrays[name][at] = rng.choice((1e308, -1e308, 1e300, 1e200))
        return f"{name}[{at}] = huge"
    if kind == "backwards":
        arrays["t"] = arrays["t"][::-1].copy()
        return "time reversed"
    if kind == "repeat-time":
        at = rng.randrange(1, n)
        arrays["t"] = arrays["t"].copy()
        arrays["t"][at] = arrays["t"][at - 1]
        return f"t[{at}] repeats"
    if kind == "constant":
        arrays[name] = np.full(n, float(arrays[name][0]))
        return f"{name} constant"
    if kind == "shift":
        arrays["t"] = arrays["t"] + rng.choice((-100.0, 5.0, 20.0, 1e9))
        return "time shifted"
    if kind == "length":
        arrays[name] = np.concatenate([arrays[name], arrays[name][:10]])
        return f"{name} longer than t"
    if kind == "dtype":
        arrays[name] = np.round(arrays[name]).astype(rng.choice((np.uint8, np.int16, np.bool_)))
        return f"{name} integer-typed"
    if kind == "shape":
        arrays[name] = np.stack([arrays[name], arrays[name]])
        return f"{name} two rows"
    if kind == "empty":
        arrays[name] = np.zeros(0)
        return f"{name} empty"
    if kind == "missing":
        del arrays[name]
        return f"{name} missing"
    if kind == "complex":
        arrays[name] = arrays[name] + 1j
        return f"{name} complex"
    if kind == "text":
        arrays[name] = np.array(["abc"] * 3)
        return f"{name} text"
    arrays[name] = arrays[name][:1]
    return f"{name} single sample"


def _csv_text(arrays, header=("time [s]", "position [m]", "vir [V]")) -> str:
    n = min(arrays["t"].size, arrays["qm"].size, arrays["vir"].size)
    out = io.StringIO()
    out.write(",".join(header) + "\n")
    for a, b, c in zip(arrays["t"][:n], arrays["qm"][:n], arrays["vir"][:n]):
        out.write(f"{a!r},{b!r},{c!r}\n")
    return out.getvalue()


def _csv_mutation(rng: random.Random) -> tuple[str, bytes]:
    r = _record()
    arrays = {"t": r.t, "qm": r.qm, "qg": r.qg, "vir": r.vir}
    kind = rng.choice(("semantic", "bom", "comma-decimal", "comma-decimal-semicolon", "semicolon", "empty", "header-only",
                       "wrong-unit", "missing-column", "text-cell", "latin1", "bytes", "crlf", "quoted", "tabs", "extra-column",
                       "no-header-units", "garbage-tail"))
    if kind == "semantic":
        what = _arrays_mutation(arrays, rng)
        arrays.setdefault("t", r.t)
        arrays.setdefault("qm", r.qm)
        arrays.setdefault("vir", r.vir)
        try:
            return f"csv: {what}", _csv_text({k: np.atleast_1d(np.asarray(v)).ravel()[:EMPS_SAMPLES] for k, v in arrays.items()}).encode()
        except (TypeError, ValueError):
            return f"csv: {what} (written as text)", _csv_text({"t": r.t, "qm": r.qm, "vir": r.vir}).encode()
    text = _csv_text(arrays)
    if kind == "bom":
        return "csv: UTF-8 BOM", b"\xef\xbb\xbf" + text.encode()
    if kind == "comma-decimal":
        return "csv: comma decimals, semicolons", text.replace(",", ";").replace(".", ",").encode()
    if kind == "comma-decimal-semicolon":
        return "csv: comma decimals and separators", text.replace(".", ",").encode()
    if kind == "semicolon":
        return "csv: semicolon separated", text.replace(",", ";").encode()
    if kind == "empty":
        return "csv: empty file", b""
    if kind == "header-only":
        return "csv: header only", text.splitlines()[0].encode() + b"\n"
    if kind == "wrong-unit":
        return "csv: position in kg", text.replace("position [m]", "position [kg]", 1).encode()
    if kind == "missing-column":
        lines = text.splitlines()
        return "csv: vir column missing", "\n".join(",".join(line.split(",")[:2]) for line in lines).encode() + b"\n"
    if kind == "text-cell":
        lines = text.splitlines()
        at = rng.randrange(1, len(lines))
        lines[at] = lines[at].replace(",", ",abc,", 1) if rng.random() < 0.5 else "abc," + lines[at].split(",", 1)[1]
        return f"csv: text in row {at}", ("\n".join(lines) + "\n").encode()
    if kind == "latin1":
        return "csv: latin-1 header", text.replace("position [m]", "position [m] é", 1).encode("latin-1")
    if kind == "bytes":
        return _byte_mutation(text.encode(), rng, b"\x00\xff" * 50)
    if kind == "crlf":
        return "csv: CRLF", text.replace("\n", "\r\n").encode()
    if kind == "quoted":
        return "csv: quoted header", text.replace("time [s]", '"time [s]"', 1).encode()
    if kind == "tabs":
        return "csv: tab separated", text.replace(",", "\t").encode()
    if kind == "extra-column":
        return "csv: ragged rows", (text + "1,2,3,4,5\n").encode()
    if kind == "no-header-units":
        return "csv: no units", text.replace(" [s]", "").replace(" [m]", "").replace(" [V]", "", 1).encode()
    return "csv: garbage tail", (text + "\x00\x01garbage\n,,,\n").encode()


_ENCODED: list = []


def _encoded() -> list:
    """The EMPS record as CAN frames (emps_drive.dbc), one (feedback, command) pair per sample,
    encoded once: like cases/data/reencode_emps_to_can.py."""
    if not _ENCODED:
        import can
        import cantools

        db = cantools.database.load_file(str(DATA / "emps_drive.dbc"))
        feedback, command = db.get_message_by_name("EMPS_FEEDBACK"), db.get_message_by_name("EMPS_COMMAND")
        r = _record()
        start = 1546300800.0
        for t, qm, vir in zip(r.t, r.qm, r.vir):
            _ENCODED.append((
                can.Message(timestamp=start + float(t), arbitration_id=feedback.frame_id, is_extended_id=False,
                            data=feedback.encode({"position": float(qm), "reference": 0.0}, strict=False)),
                can.Message(timestamp=start + float(t) + 2e-4, arbitration_id=command.frame_id, is_extended_id=True,
                            data=command.encode({"vir": float(np.clip(vir, -32.0, 32.0)), "pulses": 0.0}, strict=False))))
    return _ENCODED


def _retimed(message, timestamp: float):
    import can

    return can.Message(timestamp=timestamp, arbitration_id=message.arbitration_id, is_extended_id=message.is_extended_id,
                       data=message.data)


def _write_can(path: Path, messages) -> None:
    import can

    writer_class = {".blf": can.BLFWriter, ".asc": can.ASCWriter, ".trc": can.TRCWriter, ".log": can.CanutilsLogWriter,
                    ".mf4": can.MF4Writer}[path.suffix]
    with writer_class(str(path)) as writer:
        for message in messages:
            writer.on_message_received(message)


_CAN_CACHE: dict[str, bytes] = {}


def _can_file(suffix: str, folder: Path, messages, key: str | None = None) -> bytes:
    if key is not None and key in _CAN_CACHE:
        return _CAN_CACHE[key]
    path = folder / f"_build{suffix}"
    _write_can(path, messages)
    data = path.read_bytes()
    path.unlink()
    if key is not None:
        _CAN_CACHE[key] = data
    return data


def _short_log(suffix: str, folder: Path) -> bytes:
    return _can_file(suffix, folder, [m for pair in _encoded()[:600] for m in pair], key=f"short{suffix}")


def prepare(folder: Path) -> None:
    """Build what every measurement input starts from (the record, its CAN frames, the short logs)
    once, before a campaign forks its children."""
    folder.mkdir(parents=True, exist_ok=True)
    _record()
    _encoded()
    for suffix in (".blf", ".asc", ".trc", ".log", ".mf4"):
        _short_log(suffix, folder)


def measurement_input(seed: int, index: int, folder: Path) -> Input:
    """The ``index``-th mutated measurement file of a campaign (``folder``: scratch space)."""
    rng = random.Random(f"{seed}:measurement:{index}")
    kind = _MEASUREMENT_KINDS[index % len(_MEASUREMENT_KINDS)]
    r = _record()
    name = f"measured_{index}"
    if kind in ("mat", "npz"):
        arrays = {"t": r.t.copy(), "qm": r.qm.copy(), "qg": r.qg.copy(), "vir": r.vir.copy()}
        if rng.random() < 0.35:
            original = (DATA / "DATA_EMPS.mat").read_bytes() if kind == "mat" else _npz_bytes(arrays)
            what, data = _byte_mutation(original, rng, (DATA / "emps_drive.dbc").read_bytes())
        else:
            what = _arrays_mutation(arrays, rng)
            data = _mat_bytes(arrays) if kind == "mat" else _npz_bytes(arrays)
        file_name = f"{name}.{kind}"
        return Input("measurement", index, kind, f"{kind}: {what}", data, f".{kind}", _case_for(file_name, kind), EMPS_SAMPLES)
    if kind == "csv":
        what, data = _csv_mutation(rng)
        file_name = f"{name}.csv"
        return Input("measurement", index, kind, what, data, ".csv", _case_for(file_name, kind), EMPS_SAMPLES)
    if kind == "mdf_channels":
        data, what = _mdf_channels(rng, folder)
        file_name = f"{name}.mf4"
        return Input("measurement", index, kind, what, data, ".mf4", _case_for(file_name, kind), EMPS_SAMPLES)
    if kind == "dbc":
        what, data = _dbc_mutation(rng)
        file_name = f"{name}.dbc"
        return Input("measurement", index, kind, what, data, ".dbc", _case_for(file_name, kind), EMPS_SAMPLES)
    suffix = {"blf": ".blf", "asc": ".asc", "trc": ".trc", "candump": ".log", "mf4": ".mf4"}[kind]
    file_name = f"{name}{suffix}"
    choice = rng.random()
    if kind == "blf" and choice < 0.5:
        original = (DATA / "emps_reencoded_from_measurements.blf").read_bytes()
        what, data = _byte_mutation(original, rng, (DATA / "emps_drive.dbc").read_bytes())
        what = f"blf: {what}"
    elif choice < 0.45:
        # byte damage to a short log of this format (the whole record in text formats is slow to write)
        what, data = _byte_mutation(_short_log(suffix, folder), rng, (DATA / "emps_drive.dbc").read_bytes())
        what = f"{kind} (600 samples): {what}"
        return Input("measurement", index, kind, what, data, suffix, _case_for(file_name, kind), 600)
    else:
        what, messages = _frames_mutation(rng)
        data = _can_file(suffix, folder, messages)
        what = f"{kind}: {what}"
    return Input("measurement", index, kind, what, data, suffix, _case_for(file_name, kind), EMPS_SAMPLES)


def _frames_mutation(rng: random.Random) -> tuple[str, list]:
    """Damage to the record's frames (dropped, retimed, one absurd value); the messages to write."""
    pairs = list(_encoded())
    n = len(pairs)
    kind = rng.choice(("cut", "cut-early", "gap", "backwards", "absurd", "repeat-time", "sparse"))
    if kind == "cut":
        keep = int(n * rng.uniform(0.6, 0.97))
        pairs, what = pairs[:keep], f"frames after sample {keep} of {n} dropped"
    elif kind == "cut-early":
        start = int(n * rng.uniform(0.03, 0.4))
        pairs, what = pairs[start:], f"the first {start} samples dropped"
    elif kind == "gap":
        a = rng.randrange(n // 2)
        b = a + rng.randint(10, n // 3)
        pairs, what = pairs[:a] + pairs[b:], f"samples {a}..{b} missing"
    elif kind in ("backwards", "repeat-time"):
        at = rng.randrange(1, n)
        stamp = pairs[at][0].timestamp - 1.0 if kind == "backwards" else pairs[at - 1][0].timestamp
        pairs[at] = (_retimed(pairs[at][0], stamp), _retimed(pairs[at][1], stamp + 2e-4))
        what = f"frame time {at} goes back" if kind == "backwards" else f"sample {at} at the time of the one before"
    elif kind == "absurd":
        import cantools

        at = rng.randrange(n)
        feedback = cantools.database.load_file(str(DATA / "emps_drive.dbc")).get_message_by_name("EMPS_FEEDBACK")
        message = pairs[at][0]
        pairs[at] = (type(message)(timestamp=message.timestamp, arbitration_id=message.arbitration_id, is_extended_id=False,
                                   data=feedback.encode({"position": 99.0, "reference": 0.0}, strict=False)), pairs[at][1])
        what = f"position[{at}] at the end of its range"
    else:
        pairs, what = pairs[::50], "every 50th sample"
    return what, [m for pair in pairs for m in pair]


def _mat_bytes(arrays) -> bytes:
    import scipy.io

    buffer = io.BytesIO()
    scipy.io.savemat(buffer, arrays, do_compression=True)
    return buffer.getvalue()


def _npz_bytes(arrays) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def _mdf_channels(rng: random.Random, folder: Path) -> tuple[bytes, str]:
    from asammdf import MDF, Signal

    r = _record()
    arrays = {"t": r.t.copy(), "qm": r.qm.copy(), "qg": r.qg.copy(), "vir": r.vir.copy()}
    what = "mdf channels: intact"
    if rng.random() < 0.7:
        what = "mdf channels: " + _arrays_mutation(arrays, rng)
    path = folder / "_build_channels.mf4"
    try:
        t = np.asarray(arrays.get("t", r.t), dtype=float).ravel()
        signals = []
        for key, unit in (("qm", "m"), ("qg", "m"), ("vir", "V")):
            values = np.asarray(arrays.get(key, getattr(r, key))).ravel()
            if values.dtype.kind not in "fiub" or values.size != t.size:
                raise ValueError("not writable as an MDF channel")
            signals.append(Signal(values, t, name=key, unit=unit))
        mdf = MDF(version="4.10")
        mdf.append(signals)
        mdf.save(str(path), overwrite=True)
        mdf.close()
    except Exception:  # noqa: BLE001 -- not expressible as channels: byte damage to an intact file instead
        mdf = MDF(version="4.10")
        mdf.append([Signal(getattr(r, k), r.t, name=k, unit=u) for k, u in (("qm", "m"), ("qg", "m"), ("vir", "V"))])
        mdf.save(str(path), overwrite=True)
        mdf.close()
        what_bytes, data = _byte_mutation(path.read_bytes(), rng, b"\x00" * 64)
        path.unlink()
        return data, f"mdf channels: {what_bytes}"
    data = path.read_bytes()
    path.unlink()
    if rng.random() < 0.3:
        what_bytes, data = _byte_mutation(data, rng, b"\x00" * 64)
        what += f", then {what_bytes}"
    return data, what


def _dbc_mutation(rng: random.Random) -> tuple[str, bytes]:
    text = (DATA / "emps_drive.dbc").read_text(encoding="utf-8")
    kind = rng.choice(("signal-missing", "scale-zero", "length", "garbage", "bytes", "message-renamed", "unit-odd",
                       "start-bit", "empty", "big-endian"))
    if kind == "signal-missing":
        return "dbc: vir removed", re.sub(r" SG_ vir .*\n", "", text).encode()
    if kind == "scale-zero":
        return "dbc: position scale 0", text.replace("(5E-008,0)", "(0,0)").encode()
    if kind == "length":
        return "dbc: EMPS_FEEDBACK 4 bytes", text.replace("EMPS_FEEDBACK: 8", "EMPS_FEEDBACK: 4").encode()
    if kind == "garbage":
        at = rng.randrange(len(text))
        return "dbc: garbage inserted", (text[:at] + "}{ BO_ x" + text[at:]).encode()
    if kind == "bytes":
        return _byte_mutation(text.encode(), rng, b"\xff" * 16)
    if kind == "message-renamed":
        return "dbc: EMPS_COMMAND renamed", text.replace("EMPS_COMMAND", "EMPS_CMD").encode()
    if kind == "unit-odd":
        return "dbc: vir unit furlong", text.replace('"V" EMPS_DRIVE\n SG_ pulses', '"furlong" EMPS_DRIVE\n SG_ pulses').encode()
    if kind == "start-bit":
        return "dbc: vir overlaps", text.replace("SG_ vir : 0|16", "SG_ vir : 24|16").encode()
    if kind == "empty":
        return "dbc: empty", b""
    return "dbc: position big-endian", text.replace("0|32@1-", "7|32@0-").encode()
