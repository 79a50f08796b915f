"""A live run's log streamed to disk: appended records that load as the same Log."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from adaptive_interaction.errors import InvalidArgument
from adaptive_interaction.simulation import Log
from adaptive_interaction.simulation.log_stream import ROWS, LogStream, live_columns

SIZES = {"nq": 2, "nv": 2, "n_params": 5}


def _write(folder: Path, rows: int, chunk: int = 1000) -> LogStream:
    stream = LogStream(folder, SIZES, {"scenario": "test"}, chunk=chunk)
    columns = {name: stream.rows[name] for name in stream.dtype.names or ()}
    for k in range(rows):
        i = stream.next_row()
        columns["t"][i] = 1e-3 * k
        columns["q"][i] = (k, -k)
        columns["theta_hat"][i] = np.arange(5) + k
        columns["phase"][i] = "contact" if k % 2 else "free"
        columns["compute_time"][i] = 1e-6 * k
        stream.commit()
    return stream


def test_a_stream_loads_as_the_log_it_recorded(tmp_path: Path) -> None:
    """2500 rows in chunks of 1000 (two full writes and a partial one at close): every row
    back, in order, with the fill values of the columns not written."""
    stream = _write(tmp_path / "log", 2500)
    stream.close({"completed": True})
    log = Log.load(tmp_path / "log")
    assert len(log.t) == 2500
    assert np.array_equal(log.q[:, 0], np.arange(2500.0))
    assert np.array_equal(log.theta_hat[7], np.arange(5) + 7.0)
    assert list(log.phase[:2]) == ["free", "contact"]
    assert np.all(np.isnan(log.h_observer)) and not np.any(log.in_contact)
    assert log.metadata["scenario"] == "test" and log.metadata["completed"] is True
    assert live_columns(tmp_path / "log")["compute_time"][2499] == pytest.approx(2.499e-3)


def test_a_record_cut_short_by_a_killed_process_is_left_out(tmp_path: Path) -> None:
    stream = _write(tmp_path / "log", 10)
    stream.close()
    rows = tmp_path / "log" / ROWS
    rows.write_bytes(rows.read_bytes()[:-7])  # the last record loses its tail
    log = Log.load(tmp_path / "log")
    assert len(log.t) == 9 and log.q[8, 0] == 8.0


def test_a_record_not_committed_is_not_written(tmp_path: Path) -> None:
    """A cycle that fails halfway (its record begun, never committed) leaves no row."""
    stream = _write(tmp_path / "log", 5)
    stream.rows["t"][stream.next_row()] = 99.0  # begun, then the cycle fails
    stream.close()
    log = Log.load(tmp_path / "log")
    assert len(log.t) == 5 and 99.0 not in log.t


def test_a_folder_without_records_is_refused(tmp_path: Path) -> None:
    _write(tmp_path / "log", 3).close()
    (tmp_path / "log" / ROWS).unlink()
    with pytest.raises(InvalidArgument, match="rows.bin"):
        Log.load(tmp_path / "log")


def test_an_existing_stream_is_not_overwritten(tmp_path: Path) -> None:
    _write(tmp_path / "log", 3).close()
    with pytest.raises(InvalidArgument, match="folder"):
        LogStream(tmp_path / "log", SIZES, {})


def test_memory_stays_flat_however_many_cycles(tmp_path: Path) -> None:
    """100 000 cycles (100 s at 1 kHz) allocate no more than one chunk's worth: the rows
    go to disk, not to memory (tracemalloc's peak against the chunk's size)."""
    stream = LogStream(tmp_path / "log", SIZES, {}, chunk=1000)
    column = stream.rows["q"]
    tracemalloc.start()
    for k in range(100_000):
        column[stream.next_row()] = (k, k)
        stream.commit()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    stream.close()
    assert peak < stream.rows.nbytes  # (a few KB: the flush's bookkeeping)
    assert (tmp_path / "log" / ROWS).stat().st_size == 100_000 * stream.dtype.itemsize
