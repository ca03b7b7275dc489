"""Re-encode the EMPS estimation record (DATA_EMPS.mat) into CAN logs, as the drive would send it.

    python cases/data/reencode_emps_to_can.py      # writes the two logs beside this script

The values are the real EMPS measurements; only the encoding is ours (emps_drive.dbc):
EMPS_FEEDBACK (0x181, 1 kHz): position qm as int32 encoder counts of 5e-8 m (lossless: the
record's qm moves in whole counts) and the set-point qg as int32 nanometres; EMPS_COMMAND
(extended 0x18FF1001, 1 kHz, 0.2 ms after the feedback): the drive voltage vir as int16
millivolts (rounding: at most 0.5 mV) and the test pulses (zero in this record).
Frame times are the record's own sample times t. The BLF file stores absolute times from an
arbitrary start, 2019-01-01 00:00:00 UTC (the record has no date); the ASC file relative ones.
"""

from __future__ import annotations

import sys
from pathlib import Path

import can
import cantools
import numpy as np
import scipy.io

HERE = Path(__file__).resolve().parent
START = 1546300800.0  # 2019-01-01 00:00:00 UTC: arbitrary, the record carries no date
COMMAND_DELAY = 0.0002  # s after the feedback frame


def frames(record: Path, database: Path) -> list[can.Message]:
    data = scipy.io.loadmat(str(record))
    t, qm, qg, vir = (data[k].ravel().astype(float) for k in ("t", "qm", "qg", "vir"))
    pulses = data["pulses_N"].ravel().astype(float) if "pulses_N" in data else np.zeros_like(t)
    db = cantools.database.load_file(str(database))
    feedback, command = db.get_message_by_name("EMPS_FEEDBACK"), db.get_message_by_name("EMPS_COMMAND")
    counts = np.round(qm / 5e-8).astype(np.int64)
    if np.max(np.abs(qm - counts * 5e-8)) > 1e-12:
        sys.exit("qm is not in whole encoder counts; the encoding would not be lossless")
    out = []
    for k in range(t.size):
        raw_feedback = {"position": int(counts[k]), "reference": int(round(qg[k] * 1e9))}
        raw_command = {"vir": int(round(vir[k] * 1000)), "pulses": int(round(pulses[k] * 1000))}
        out.append(can.Message(timestamp=t[k], arbitration_id=feedback.frame_id, is_extended_id=False,
                               data=feedback.encode(raw_feedback, scaling=False), channel=0))
        out.append(can.Message(timestamp=t[k] + COMMAND_DELAY, arbitration_id=command.frame_id, is_extended_id=True,
                               data=command.encode(raw_command, scaling=False), channel=0))
    return out


def main() -> None:
    messages = frames(HERE / "DATA_EMPS.mat", HERE / "emps_drive.dbc")
    stem = HERE / "emps_reencoded_from_measurements"
    with can.BLFWriter(str(stem.with_suffix(".blf"))) as writer:
        for message in messages:
            writer.on_message_received(can.Message(timestamp=START + message.timestamp, arbitration_id=message.arbitration_id,
                                                   is_extended_id=message.is_extended_id, data=message.data, channel=0))
    asc = stem.with_suffix(".asc")
    with can.ASCWriter(str(asc)) as writer:
        for message in messages:
            writer.on_message_received(message)
    # python-can dates the ASC header with the time of writing; give it the fixed start instead
    # so that running this script again gives the same file
    lines = asc.read_text(encoding="ascii").splitlines(keepends=True)
    stamp = "Tue Jan 01 00:00:00.000 2019"
    lines = [f"date {stamp}\n" if line.startswith("date ") else
             f"Begin Triggerblock {stamp}\n" if line.startswith("Begin Triggerblock") else line for line in lines]
    asc.write_text("".join(lines), encoding="ascii")
    print(f"wrote {stem}.blf and .asc: {len(messages)} frames")


if __name__ == "__main__":
    main()
