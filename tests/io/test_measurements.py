"""Importers against real files: python-can's and cantools' own test logs, and the EMPS record.

Expected frame counts were read off the log files themselves (the comments say what is in
each); expected decoded values are cantools' own test expectations (``*_expected.json``).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from mechsim.errors import DataError
from mechsim.io.measurements import Pdo, PdoEntry, Source, decode_log, iter_frames, read_measurement
from tests.conftest import CASES, ROOT

CAN = ROOT / "tests" / "data" / "can"
EMPS = CASES / "data" / "DATA_EMPS.mat"


def counts(path: Path) -> tuple[int, int, int, int]:
    frames = list(iter_frames(path))
    return (len(frames), sum(f.is_error_frame for f in frames), sum(f.is_remote_frame for f in frames), sum(f.is_fd for f in frames))


# (file, frames, error frames, remote frames, CAN FD frames)
LOGS = [
    # 3 ErrorFrame lines + 1 CANFD ErrorFrame; remote 100/200/300 "Tx r" + the CANFD 50005x
    # remote; CAN FD 300, 50005x, 4EE and the FD error frame; J1939TP lines are not frames
    ("pythoncan_logfile.asc", 20, 4, 4, 4),
    # 3 ErrorFrame lines, remote 200 and 300 ("Tx r"), 7 data frames
    ("pythoncan_logfile_errorframes.asc", 12, 3, 2, 0),
    ("pythoncan_logfile_vector_fd.asc", 4, 0, 0, 4),
    ("pythoncan_test_CanFdMessage.asc", 3, 0, 0, 3),
    ("pythoncan_test_CanMessage.asc", 2, 0, 0, 0),
    # python-can's test expectations: 0x64 data frame at 1 s, error frame 0x1FFFFFFF at 73 s
    ("pythoncan_logfile_2017.blf", 2, 1, 0, 0),
    ("pythoncan_test_CanMessage.blf", 2, 0, 0, 0),
    ("pythoncan_test_CanFdMessage.blf", 2, 0, 0, 2),
    ("pythoncan_test_CanMessage.trc", 2, 0, 0, 0),
    # 10 DT data records and 1 RR remote record; the ST status record is not a frame
    ("pythoncan_test_CanMessage_V1_1.trc", 11, 0, 1, 0),
    ("pythoncan_test_CanMessage_V2_1.trc", 11, 0, 1, 0),
]


@pytest.mark.parametrize("name, frames, errors, remote, fd", LOGS, ids=[entry[0] for entry in LOGS])
def test_python_can_logs_have_the_right_frames(name, frames, errors, remote, fd):
    assert counts(CAN / name) == (frames, errors, remote, fd)


def test_large_asc_frame_count_matches_its_data_lines():
    """issue_1256.asc: every ``<time> <channel> <id> Rx|Tx d ...`` line is one frame."""
    path = CAN / "pythoncan_issue_1256.asc"
    pattern = re.compile(r"^\s*\d+\.\d+\s+\d+\s+[0-9A-Fa-f]+x?\s+(Rx|Tx)\s+d\s")
    lines = sum(1 for line in path.read_text().splitlines() if pattern.match(line))
    assert lines == 1457
    assert counts(path)[0] == lines


def test_blf_frames_are_python_cans_expected_messages():
    frames = list(iter_frames(CAN / "pythoncan_logfile_2017.blf"))
    assert (frames[0].time, frames[0].arbitration_id, frames[0].data) == (1.0, 0x64, bytes(range(1, 9)))
    assert frames[1].is_error_frame and frames[1].arbitration_id == 0x1FFFFFFF and frames[1].time == 73.0
    fd = list(iter_frames(CAN / "pythoncan_test_CanFdMessage.blf"))[0]
    assert fd.is_fd and fd.data == bytes(range(64)) and fd.arbitration_id == 0x4444444


def test_abs_bremse33_decodes_to_cantools_expected_wheel_speeds():
    expected = json.loads((CAN / "cantools_abs_bremse33_expected.json").read_text())["expected"]
    decoded = decode_log(CAN / "cantools_abs_bremse33_candump.log", CAN / "cantools_abs.dbc")
    assert [d.message for d in decoded] == ["BREMSE_33"] * 9
    for signal, values in expected.items():
        assert [d.values[signal] for d in decoded] == values


def test_abs_log_with_time_going_back_is_rejected_by_the_importer():
    """The log's time stamps are not monotonic (frame 6 is 5 us before frame 5): a measurement
    cannot be put on a time base, so the importer names the frame."""
    with pytest.raises(DataError) as error:
        read_measurement(CAN / "cantools_abs_bremse33_candump.log", [Source("v", "BREMSE_33.whlspeed_FL")],
                         database=CAN / "cantools_abs.dbc")
    assert error.value.frame == 6 and "back in time" in str(error.value)
    assert "cantools_abs_bremse33_candump.log" in str(error.value)


def test_socialledge_decodes_like_cantools_decode():
    expected = json.loads((CAN / "cantools_socialledge_expected.json").read_text())["expected"]
    decoded = {f"{d.arbitration_id:#05x}".upper().replace("0X", "0x"): d for d in decode_log(
        CAN / "cantools_socialledge_candump.log", CAN / "cantools_socialledge.dbc")}
    sonars = decoded["0x0C8"]
    assert sonars.message == "SENSOR_SONARS" and sonars.values == expected["0x0C8 SENSOR_SONARS"]  # multiplexed, mux 0
    assert decoded["0x1F4"].values == expected["0x1F4 IO_DEBUG"]  # enum choice decoded by name
    assert decoded["0x064"].values is None and "10 bytes" in decoded["0x064"].error and "says 1" in decoded["0x064"].error
    assert decoded["0x1F3"].message is None and "0x1f3" in decoded["0x1F3"].error


def test_socialledge_wrong_frame_length_is_a_data_error_naming_the_frame():
    with pytest.raises(DataError) as error:
        read_measurement(CAN / "cantools_socialledge_candump.log", [Source("hb", "DRIVER_HEARTBEAT.DRIVER_HEARTBEAT_cmd")],
                         database=CAN / "cantools_socialledge.dbc")
    assert error.value.frame == 2 and "10 bytes" in str(error.value)


def test_one_frame_is_not_a_time_base():
    """IO_DEBUG appears once in the log: no time base can be made of it (the bad-length
    heartbeat and the unknown 0x1F3 are other messages and are skipped, not errors)."""
    with pytest.raises(DataError, match="fewer than two frames"):
        read_measurement(CAN / "cantools_socialledge_candump.log", [Source("a", "IO_DEBUG.IO_DEBUG_test_float")],
                         database=CAN / "cantools_socialledge.dbc")


def test_emps_record_re_encoded_as_can_decodes_to_the_record(tmp_path):
    """The BLF (absolute times) and ASC (relative times) logs give the .mat record back:
    position exactly (whole encoder counts), vir to its 1 mV rounding, both from time zero."""
    data = scipy.io.loadmat(EMPS)
    qm, vir, t = (data[k].ravel() for k in ("qm", "vir", "t"))
    sources = [Source("position", "EMPS_FEEDBACK.position"), Source("vir", "EMPS_COMMAND.vir")]
    logs = {}
    for suffix in ("blf", "asc"):
        m = read_measurement(CASES / "data" / f"emps_reencoded_from_measurements.{suffix}", sources,
                             database=CASES / "data" / "emps_drive.dbc", merge="nearest")
        assert m.frames == 2 * t.size and m.error_frames == 0
        np.testing.assert_array_equal(m.signals["position"], np.round(qm / 5e-8) * 5e-8)
        np.testing.assert_allclose(m.signals["vir"], vir, rtol=0, atol=0.0005 + 1e-12)
        assert m.time[0] == 0.0
        np.testing.assert_allclose(m.time, t - t[0], rtol=0, atol=5e-7)  # BLF: float64 of absolute epoch times
        assert m.unit("position") == "m" and m.unit("vir") == "V"  # units from the DBC
        logs[suffix] = m
    assert logs["blf"].start_time == pytest.approx(1546300800.0) and logs["asc"].start_time == 0.0


def test_merging_messages_of_other_timing():
    """vir is sent 0.2 ms after qm: nearest takes the same sample, previous the one before,
    linear 0.8 of the way from the one before (the frame times jitter, hence the tolerance)."""
    sources = [Source("position", "EMPS_FEEDBACK.position"), Source("vir", "EMPS_COMMAND.vir")]
    path, database = CASES / "data" / "emps_reencoded_from_measurements.asc", CASES / "data" / "emps_drive.dbc"
    by = {merge: read_measurement(path, sources, database=database, merge=merge).signals["vir"] for merge in ("nearest", "previous", "linear")}
    np.testing.assert_array_equal(by["previous"][1:], by["nearest"][:-1])
    np.testing.assert_allclose(by["linear"][1:], 0.2 * by["previous"][1:] + 0.8 * by["nearest"][1:], rtol=0, atol=1e-3)


# ------------------------------------------------------------------ CANopen PDO without a database
def test_pdo_mapping_decodes_little_endian_objects(tmp_path):
    """A synthetic ASC log (written here) of TPDO1 0x181 mapping 0x6064 position actual value
    (int32, 1e-6 m per count) and 0x606C velocity actual value (int32, 1e-6 m/s per count)."""
    import can

    path = tmp_path / "synthetic_canopen_tpdo1.asc"
    positions = np.array([0, 1500, -2500, 2**31 - 1])
    velocities = np.array([10, -20, 30, -(2**31)])
    with can.ASCWriter(str(path)) as writer:
        for k, (p, v) in enumerate(zip(positions, velocities)):
            data = int(p).to_bytes(4, "little", signed=True) + int(v).to_bytes(4, "little", signed=True)
            writer.on_message_received(can.Message(timestamp=0.01 * k, arbitration_id=0x181, data=data, is_extended_id=False))
            writer.on_message_received(can.Message(timestamp=0.01 * k + 0.001, arbitration_id=0x701, data=b"\x05", is_extended_id=False))
    pdo = Pdo(0x181, (PdoEntry("position", 32, True, 1e-6, 0x6064), PdoEntry("velocity", 32, True, 1e-6, 0x606C)), "TPDO1")
    m = read_measurement(path, [Source("x", "TPDO1.position", unit="m"), Source("v", "TPDO1.velocity", unit="m/s")], pdos=(pdo,))
    np.testing.assert_allclose(m.signals["x"], positions * 1e-6)
    np.testing.assert_allclose(m.signals["v"], velocities * 1e-6)
    np.testing.assert_allclose(m.time, [0.0, 0.01, 0.02, 0.03], atol=1e-9)
    assert m.skipped_frames == 4  # the heartbeats


def test_pdo_too_short_frame_is_a_data_error(tmp_path):
    import can

    path = tmp_path / "synthetic_short_pdo.asc"
    with can.ASCWriter(str(path)) as writer:
        writer.on_message_received(can.Message(timestamp=0.0, arbitration_id=0x181, data=b"\x01\x02\x03\x04"))
        writer.on_message_received(can.Message(timestamp=0.1, arbitration_id=0x181, data=b"\x01\x02"))
    pdo = Pdo(0x181, (PdoEntry("position", 32, True),), "TPDO1")
    with pytest.raises(DataError) as error:
        read_measurement(path, [Source("x", "TPDO1.position")], pdos=(pdo,))
    assert error.value.frame == 2 and "2 bytes" in str(error.value)


# ------------------------------------------------------------------ tables
def test_csv_units_from_header_separator_and_decimal_comma(tmp_path):
    path = tmp_path / "bench.csv"
    path.write_text("time [ms];position [mm];speed (rpm)\n0;1,5;60\n1;2,5;120\n2;3,5;180\n", encoding="utf-8")
    m = read_measurement(path, [Source("x", "position"), Source("w", "speed")], separator=";", decimal=",")
    np.testing.assert_allclose(m.time, [0.0, 0.001, 0.002])
    np.testing.assert_allclose(m.signals["x"], [1.5e-3, 2.5e-3, 3.5e-3])
    np.testing.assert_allclose(m.signals["w"], np.array([60, 120, 180]) * 2 * np.pi / 60)
    assert m.unit("x") == "m"


@pytest.mark.parametrize("text, line, words", [
    ("t,x\n0,1\n1,\n2,3\n", 3, "gap"),  # an empty cell
    ("t,x\n0,1\n1,2\n0.5,3\n", 4, "does not increase"),  # time going back
])
def test_bad_csv_rows_are_errors_naming_the_line(tmp_path, text, line, words):
    path = tmp_path / "bench.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DataError) as error:
        read_measurement(path, [Source("x", "x")])
    assert error.value.line == line and words in str(error.value) and "bench.csv:" in str(error.value)


def test_gaps_are_interpolated_when_allowed(tmp_path):
    path = tmp_path / "gap.csv"
    path.write_text("t,x\n0,1\n1,\n2,3\n", encoding="utf-8")
    np.testing.assert_allclose(read_measurement(path, [Source("x", "x")], allow_gaps=True).signals["x"], [1, 2, 3])


def test_missing_signal_lists_what_is_there():
    with pytest.raises(DataError, match="available: .*qm"):
        read_measurement(EMPS, [Source("x", "qx")])


def test_npz_reads_like_mat(tmp_path):
    data = scipy.io.loadmat(EMPS)
    np.savez(tmp_path / "emps.npz", t=data["t"].ravel(), qm=data["qm"].ravel())
    a = read_measurement(EMPS, [Source("x", "qm")])
    b = read_measurement(tmp_path / "emps.npz", [Source("x", "qm")])
    np.testing.assert_array_equal(a.signals["x"], b.signals["x"])
    np.testing.assert_array_equal(a.time, b.time)


# ------------------------------------------------------------------ MDF4 (asammdf, in the test extra)
def test_mdf4_channels_with_units(tmp_path):
    """An MDF4 file (written here with asammdf) holding the EMPS record's qm in mm."""
    asammdf = pytest.importorskip("asammdf", reason="MDF4 is an optional extra: pip install 'mechsim[mdf]'")
    data = scipy.io.loadmat(EMPS)
    t, qm = data["t"].ravel()[:500], data["qm"].ravel()[:500]
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(qm * 1000, t, name="position", unit="mm")])
    path = tmp_path / "emps_head_in_mm.mf4"
    mdf.save(path, overwrite=True)
    m = read_measurement(path, [Source("x", "position")])
    np.testing.assert_allclose(m.signals["x"], qm, rtol=1e-15, atol=1e-18)
    assert m.unit("x") == "m" and m.time[0] == 0.0


def test_mf4_can_bus_log_decodes_with_the_database(tmp_path):
    pytest.importorskip("asammdf", reason="MF4 CAN logs need asammdf: pip install 'mechsim[mdf]'")
    import can

    frames = list(can.ASCReader(str(CASES / "data" / "emps_reencoded_from_measurements.asc")))[:400]
    path = tmp_path / "emps_head_can.mf4"
    with can.MF4Writer(str(path)) as writer:
        for frame in frames:
            writer.on_message_received(frame)
    m = read_measurement(path, [Source("x", "EMPS_FEEDBACK.position")], database=CASES / "data" / "emps_drive.dbc")
    assert m.frames == 400
    np.testing.assert_array_equal(m.signals["x"], scipy.io.loadmat(EMPS)["qm"].ravel()[:200])


def test_python_can_csv_log_is_a_can_log_when_a_database_is_given(tmp_path):
    import can

    frames = list(can.ASCReader(str(CASES / "data" / "emps_reencoded_from_measurements.asc")))[:100]
    path = tmp_path / "emps_head_can.csv"
    with can.CSVWriter(str(path)) as writer:
        for frame in frames:
            writer.on_message_received(frame)
    m = read_measurement(path, [Source("x", "EMPS_FEEDBACK.position"), Source("v", "EMPS_COMMAND.vir")],
                         database=CASES / "data" / "emps_drive.dbc")
    np.testing.assert_array_equal(m.signals["x"], scipy.io.loadmat(EMPS)["qm"].ravel()[:50])
