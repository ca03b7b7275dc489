"""CSV tables: mechsim's fast writer gives exactly the text pandas writes with the same format."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mechsim.io.results import CSV_FORMAT, csv_text


def pandas_text(frame: pd.DataFrame) -> str:
    return frame.to_csv(float_format=CSV_FORMAT, lineterminator="\n")


@pytest.mark.parametrize("rows", [0, 1, 2500])
def test_a_numeric_table_is_written_as_pandas_writes_it(rows):
    rng = np.random.default_rng(7)
    frame = pd.DataFrame(rng.standard_normal((rows, 4)) * np.array([1e-9, 1.0, 1e6, 3e-3]),
                         columns=["position [m]", "force, measured [N]", "count", 'say "x"'],
                         index=pd.Index(np.arange(rows) * 1.25e-4, name="time [s]"))
    frame["count"] = np.arange(rows)  # an integer column
    assert csv_text(frame) == pandas_text(frame)


def test_missing_values_and_text_columns_are_left_to_pandas():
    frame = pd.DataFrame({"mode": [1, 2, 3], "frequency [Hz]": [0.0, 80.6, np.nan], "kind": ["rigid", "x", "y"]})
    assert csv_text(frame) == pandas_text(frame)
    assert csv_text(frame[["mode", "frequency [Hz]"]]) == pandas_text(frame[["mode", "frequency [Hz]"]])
