"""Corrupted measurement files end in one mechsim DataError naming the file -- never a crash or a hang.

Seeded: each run makes the same few hundred truncated, byte-flipped and spliced variants of
small real files of every supported type. A variant may still be a valid file (a flipped data
byte is just another value); then it must read. Anything but a Measurement or a DataError that
names the file fails the test, and so does a read taking more than 10 s.
"""

from __future__ import annotations

import random
import signal
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from mechsim.errors import DataError
from mechsim.io.measurements import Source, read_measurement
from tests.conftest import CASES, ROOT

CAN = ROOT / "tests" / "data" / "can"
DBC = CASES / "data" / "emps_drive.dbc"
VARIANTS_PER_FILE = 40
SEED = 20261214


@pytest.fixture(scope="module")
def seeds(tmp_path_factory) -> dict[str, tuple[Path, dict]]:
    """Small valid files of each type, cut from the EMPS record and the reference CAN logs."""
    import can

    folder = tmp_path_factory.mktemp("seeds")
    data = scipy.io.loadmat(CASES / "data" / "DATA_EMPS.mat")
    t, qm, vir = (data[k].ravel()[:300] for k in ("t", "qm", "vir"))
    csv = folder / "emps_head.csv"
    csv.write_text("time [s],position [m],vir [V]\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t, qm, vir)))
    mat = folder / "emps_head.mat"
    scipy.io.savemat(mat, {"t": t, "qm": qm, "vir": vir}, do_compression=True)
    npz = folder / "emps_head.npz"
    np.savez_compressed(npz, t=t, qm=qm, vir=vir)
    asc_lines = (CASES / "data" / "emps_reencoded_from_measurements.asc").read_text().splitlines(keepends=True)
    asc = folder / "emps_head.asc"
    asc.write_text("".join(asc_lines[:205]) + "End TriggerBlock\n")
    blf = folder / "emps_head.blf"
    with can.BLFWriter(str(blf)) as writer:
        for message in can.ASCReader(str(asc)):
            writer.on_message_received(message)
    table = {"sources": [Source("x", "qm"), Source("v", "vir")]}
    csv_sources = {"sources": [Source("x", "position"), Source("v", "vir")]}
    can_sources = {"sources": [Source("x", "EMPS_FEEDBACK.position"), Source("v", "EMPS_COMMAND.vir")], "database": DBC}
    other_can = {"sources": [Source("x", "EMPS_FEEDBACK.position")], "database": DBC}
    return {
        "csv": (csv, csv_sources), "mat": (mat, table), "npz": (npz, table), "asc": (asc, can_sources), "blf": (blf, can_sources),
        "trc": (CAN / "pythoncan_test_CanMessage_V2_1.trc", other_can),
        "asc_fd": (CAN / "pythoncan_logfile.asc", other_can),
        "blf_2017": (CAN / "pythoncan_logfile_2017.blf", other_can),
        "candump": (CAN / "cantools_socialledge_candump.log",
                    {"sources": [Source("x", "IO_DEBUG.IO_DEBUG_test_float")], "database": CAN / "cantools_socialledge.dbc"}),
    }


def mutate(original: bytes, other: bytes, rng: random.Random) -> tuple[str, bytes]:
    kind = rng.choice(("truncate", "flip", "splice", "zero", "duplicate"))
    n = len(original)
    if kind == "truncate":
        return kind, original[: rng.randrange(0, n)]
    if kind == "flip":
        data = bytearray(original)
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(n)] ^= 1 << rng.randrange(8)
        return kind, bytes(data)
    if kind == "splice":  # a piece of another file put into this one
        cut, start = rng.randrange(n), rng.randrange(len(other))
        return kind, original[:cut] + other[start: start + rng.randint(1, 400)] + original[cut + rng.randint(0, 50):]
    if kind == "zero":
        start = rng.randrange(n)
        return kind, original[:start] + bytes(rng.randint(1, 64)) + original[start + 64:]
    start = rng.randrange(n)
    return kind, original[:start] + original[start: start + rng.randint(1, 200)] * rng.randint(2, 5) + original[start:]


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


@pytest.mark.parametrize("kind", ["csv", "mat", "npz", "asc", "blf", "trc", "asc_fd", "blf_2017", "candump"])
def test_corrupted_files_give_data_errors(kind, seeds, tmp_path):
    path, options = seeds[kind]
    original = path.read_bytes()
    other = seeds["blf" if kind != "blf" else "csv"][0].read_bytes()
    rng = random.Random(f"{SEED}-{kind}")
    outcomes = {"read": 0, "DataError": 0}
    previous = signal.signal(signal.SIGALRM, _alarm)
    try:
        for i in range(VARIANTS_PER_FILE):
            how, data = mutate(original, other, rng)
            target = tmp_path / f"variant{i}_{how}{path.suffix}"
            target.write_bytes(data)
            signal.alarm(10)
            try:
                read_measurement(target, **options)
                outcomes["read"] += 1
            except DataError as error:
                assert target.name in str(error), f"{how}: error does not name the file: {error}"
                outcomes["DataError"] += 1
            except Hang:
                pytest.fail(f"{target.name} ({how}): reading took more than 10 s")
            except Exception as error:  # the defect this test exists for
                pytest.fail(f"{target.name} ({how}): {type(error).__name__}: {error}")
            finally:
                signal.alarm(0)
    finally:
        signal.signal(signal.SIGALRM, previous)
    assert outcomes["DataError"] > 0  # the corruptions do reach the checks
