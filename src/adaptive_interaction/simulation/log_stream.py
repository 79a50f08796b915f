"""A log that streams to disk as the run goes: fixed-size records appended to one file.

A live run may last an hour (3.6 million cycles): its rows cannot wait in memory. Each cycle
fills one record of a NumPy structured dtype in a preallocated chunk; a full chunk is
appended to ``rows.bin`` with one write, and ``header.json`` beside it holds the dtype, the
sizes and the run's metadata. The format appends (no index to rewrite), loses at most the
unwritten chunk if the process itself is killed, and is read back by memory-mapping the
file: :func:`load_stream` gives the same :class:`~adaptive_interaction.simulation.Log` as
a simulated run, whose columns are views of the mapped file (memory stays flat however
long the run was). NumPy alone reads it; nothing else is needed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidArgument
from .log import COLUMNS, HEADER, LIVE_COLUMNS, ROWS, live_columns, open_records

__all__ = ["HEADER", "LIVE_COLUMNS", "ROWS", "LogStream", "live_columns", "open_records"]


def record_dtype(sizes: dict[str, int]) -> np.dtype[Any]:
    """One cycle's record: every :class:`Log` column and :data:`LIVE_COLUMNS`."""
    fields = []
    for name, (width, dtype, _) in {**COLUMNS, **LIVE_COLUMNS}.items():
        shape = () if width is None else (sizes.get(str(width), width),)
        fields.append((name, np.dtype(dtype), shape))  # type: ignore[call-overload]
    return np.dtype(fields)


class LogStream:
    """Records written one cycle at a time, appended to ``folder`` a chunk at a time.

    Args:
        folder: Where ``rows.bin`` and ``header.json`` go (created; must not hold a stream).
        sizes: The widths named in the columns (``nq``, ``nv``, ``n_params``).
        metadata: The run's metadata (JSON-serialisable), written in the header.
        chunk: Records per write.
    """

    def __init__(
        self,
        folder: str | Path,
        sizes: dict[str, int],
        metadata: dict[str, object],
        chunk: int = 1000,
    ) -> None:
        self.folder = Path(folder).expanduser()
        self.folder.mkdir(parents=True, exist_ok=True)
        if (self.folder / ROWS).exists():
            raise InvalidArgument("folder", "a folder without a log stream", str(self.folder))
        self.dtype = record_dtype(sizes)
        self.metadata = dict(metadata)
        self.sizes = dict(sizes)
        self._write_header()
        self.rows = np.zeros(chunk, dtype=self.dtype)
        #: The record of the current cycle (a view into the chunk).
        self.filled = 0
        self.written = 0
        self._file = (self.folder / ROWS).open("ab")
        for name, (_, _, fill) in {**COLUMNS, **LIVE_COLUMNS}.items():
            self.rows[name] = fill

    @property
    def cycles(self) -> int:
        """Records taken so far (written or waiting in the chunk)."""
        return self.written + self.filled

    def next_row(self) -> int:
        """The index in :attr:`rows` of the record being written; :meth:`commit` counts it
        (a cycle that fails halfway leaves no record)."""
        return self.filled

    def commit(self) -> None:
        """Count the record written at :meth:`next_row`'s index; append a full chunk."""
        self.filled += 1
        if self.filled == len(self.rows):
            self.flush()

    def flush(self) -> None:
        """Append the filled records to the file."""
        if self.filled:
            self.rows[: self.filled].tofile(self._file)
            self._file.flush()
            self.written += self.filled
            self.filled = 0

    def close(self, metadata: dict[str, object] | None = None) -> Path:
        """Flush, close, and rewrite the header with ``metadata`` added; return the folder."""
        if not self._file.closed:
            self.flush()
            self._file.close()
        if metadata:
            self.metadata.update(metadata)
        self._write_header()
        return self.folder

    def _write_header(self) -> None:
        header = {
            "format": "adaptive-interaction log stream 1",
            "sizes": self.sizes,
            "dtype": self.dtype.descr,
            "metadata": self.metadata,
        }
        # Written beside, then moved over: a kill mid-write leaves the old header, never half.
        partial = self.folder / (HEADER + ".partial")
        partial.write_text(json.dumps(header, indent=1))
        os.replace(partial, self.folder / HEADER)
