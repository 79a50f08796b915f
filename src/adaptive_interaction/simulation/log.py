"""The record of a run: :class:`Log` (one row per control step) and its :class:`Recorder`.

The schema is written once, as :class:`Log`'s fields; :data:`COLUMNS` gives each array's row
width (in terms of the run's sizes), dtype and fill value, and the :class:`Recorder`
preallocates every array from it and writes rows in place.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .._validation import FloatArray, output_file
from ..control import Phase
from ..errors import FileNotFound, InvalidArgument


@dataclass(frozen=True, eq=False)
class Log:
    """What a run recorded, one row per control step.

    Attributes:
        t: Time [s], (N,).
        q, dq: True joint position [rad] (N, nq) and velocity [rad/s] (N, nv): the plant's
            state (the controller sees it through the sensor model and the faults).
        q_d, dq_d, ddq_d: Joint reference (N, nq), (N, nv), (N, nv).
        tau: Applied torque [N m] (N, nv).
        x, x_d: Tip position and its reference in the world [m] (N, 3).
        h, h_hat: True wrench on the environment at the step's state, and the estimate after
            the step's update, world-aligned [N, N m] (N, 6).
        phase: Controller phase per step, strings (N,).
        theta_hat: Parameter estimate ``π̂`` before the step (N, n_params).
        shift: Force-loop shift ``δx_n`` [m] (N,).
        in_contact: Whether the controller considers itself in contact (N,): the
            detector's state with contact detection, else whether the contact task runs.
        h_bound: The estimate's stiction ambiguity per component after the step, world-aligned
            [N, N m] (N, 6): ``|ĥ − h|`` cannot be resolved below it by any sensorless
            estimate (:func:`~adaptive_interaction.estimation.stiction_bound`); zero in the
            components that are not estimated and on arms without Coulomb friction.
        h_model_bound: What the model's uncertainty hides from the estimate per component,
            world-aligned [N, N m] (N, 6): three standard deviations of ``ĥ − h`` from the
            identified parameters' covariance and the model error left
            (:func:`~adaptive_interaction.estimation.model_bounds`), plus what the
            encoder's resolution hides (the model evaluated half a step off), from the
            step the identification ended (or the first, with a stated
            ``model_uncertainty`` or a quantised encoder);
            zero before, where nothing estimates it, and in components not estimated.
        h_observer: The momentum observer's wrench estimate at the step's state (N, 6)
            (NaN without an observer).
        excitation: Windowed excitation of (12) after the step (N, 3): rank, smallest
            normalised eigenvalue, condition number (NaN without a monitor).
        wrench_excitation: The same for (18) (N, 3).
        n_hat: The contact normal the controller used at the step (N, 3): the estimate
            ``n̂`` with ``normal_estimation``, else the given normal.
        metadata: Scenario name, parameter and wrench names, contact, desired force.
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    q_d: FloatArray
    dq_d: FloatArray
    ddq_d: FloatArray
    tau: FloatArray
    x: FloatArray
    x_d: FloatArray
    h: FloatArray
    h_hat: FloatArray
    phase: np.ndarray
    theta_hat: FloatArray
    shift: FloatArray
    in_contact: np.ndarray
    h_bound: FloatArray
    h_model_bound: FloatArray
    h_observer: FloatArray
    excitation: FloatArray
    wrench_excitation: FloatArray
    n_hat: FloatArray
    metadata: dict[str, object] = field(default_factory=dict)

    def save(self, path: str | Path) -> Path:
        """Write the log to a compressed ``.npz`` file; return its path.

        NumPy appends ``.npz`` to a ``path`` without it (``run.log`` → ``run.log.npz``:
        the returned path, which :meth:`load` also finds from ``run.log``). Missing parent
        directories are created, so a finished run is never lost to a typo'd folder.
        """
        path = output_file("path", path)
        arrays = {name: getattr(self, name) for name in LOG_ARRAYS}
        np.savez_compressed(path, metadata=json.dumps(self.metadata), **arrays)
        return _npz_path(path)

    @classmethod
    def load(cls, path: str | Path) -> Log:
        """Read a log written by :meth:`save` (given the path passed to it or the one it
        returned), or the folder a live run streamed its log to."""
        if not isinstance(path, (str, os.PathLike)) or not str(path):
            raise InvalidArgument("path", "a log written by Log.save (a file path)", repr(path))
        path = Path(path).expanduser()
        if path.is_dir():  # a live run's log, streamed to disk (:mod:`.log_stream`)
            return load_stream(path)
        if not path.exists() and _npz_path(path).exists():
            path = _npz_path(path)
        if not path.exists():
            raise FileNotFound("path", "a log written by Log.save", f"{path}: no such file")
        if path.is_file() and _magic(path) != b"PK":  # not a zip (NumPy would speak of pickles)
            raise InvalidArgument(
                "path", "a log written by Log.save", f"{path}: not an .npz archive"
            )
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: np.array(data[name]) for name in LOG_ARRAYS if name in data}
                for name in set(LOG_ARRAYS) - set(arrays):  # a column newer than the file
                    width, dtype, fill = COLUMNS[name]
                    if not isinstance(width, int):
                        raise KeyError(name)
                    arrays[name] = np.full((len(arrays["t"]), width), fill, dtype=dtype)  # type: ignore[call-overload]
                metadata = json.loads(str(data["metadata"]))
        except (OSError, KeyError, ValueError) as error:
            raise InvalidArgument(
                "path", "a log written by Log.save", f"{path}: {error}"
            ) from error
        return cls(**arrays, metadata=metadata)

    def slice(self, mask: np.ndarray) -> Log:
        """The rows selected by a boolean ``mask`` (N,)."""
        arrays = {name: getattr(self, name)[mask] for name in LOG_ARRAYS}
        return Log(**arrays, metadata=self.metadata)


#: The array fields of :class:`Log`, in order (everything but ``metadata``).
LOG_ARRAYS: tuple[str, ...] = tuple(f.name for f in fields(Log) if f.name != "metadata")

#: Per array: row width (an int, or ``"nq"``, ``"nv"``, ``"n_params"``; ``None`` for a
#: scalar per row), dtype and fill value.
COLUMNS: dict[str, tuple[int | str | None, object, object]] = {
    "t": (None, float, 0.0),
    "q": ("nq", float, 0.0),
    "dq": ("nv", float, 0.0),
    "q_d": ("nq", float, 0.0),
    "dq_d": ("nv", float, 0.0),
    "ddq_d": ("nv", float, 0.0),
    "tau": ("nv", float, 0.0),
    "x": (3, float, 0.0),
    "x_d": (3, float, 0.0),
    "h": (6, float, 0.0),
    "h_hat": (6, float, 0.0),
    "phase": (None, f"<U{max(len(p.value) for p in Phase)}", ""),
    "theta_hat": ("n_params", float, 0.0),
    "shift": (None, float, 0.0),
    "in_contact": (None, bool, False),
    "h_bound": (6, float, 0.0),
    "h_model_bound": (6, float, 0.0),
    "h_observer": (6, float, np.nan),
    "excitation": (3, float, np.nan),
    "wrench_excitation": (3, float, np.nan),
    "n_hat": (3, float, np.nan),
}
#: The file of a streamed log's records and the one of their description, in its folder.
ROWS, HEADER = "rows.bin", "header.json"
#: Columns a live run records beyond :class:`~adaptive_interaction.simulation.Log`'s: the
#: torque sent (after the robot's gravity, saturation and rate limit) [N m], the one the
#: robot reported applying [N m], the robot's gravity compensation [N m], the robot's clock
#: [s], the step's compute time [s] and the robot-time gap since the previous cycle [s].
LIVE_COLUMNS: dict[str, tuple[int | str | None, object, object]] = {
    "command": ("nv", float, 0.0),
    "commanded": ("nv", float, 0.0),
    "gravity": ("nv", float, 0.0),
    "robot_time": (None, float, 0.0),
    "compute_time": (None, float, 0.0),
    "gap": (None, float, 0.0),
}


if tuple(COLUMNS) != LOG_ARRAYS:  # pragma: no cover - a schema edit in one place only
    raise AssertionError(f"COLUMNS {tuple(COLUMNS)} != Log's arrays {LOG_ARRAYS}")


class Recorder:
    """Preallocated arrays for ``steps`` rows of a :class:`Log`; :meth:`finish` wraps them.

    Args:
        steps: Number of control steps (rows).
        sizes: The widths named in :data:`COLUMNS` (``nq``, ``nv``, ``n_params``).
    """

    def __init__(self, steps: int, sizes: dict[str, int]) -> None:
        _check_fits(steps, _rows(1, sizes))
        self.arrays: dict[str, np.ndarray] = _rows(steps, sizes)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def finish(self, metadata: dict[str, object], rows: int | None = None) -> Log:
        """The :class:`Log` of the recorded rows (the first ``rows`` of them: a run that
        stopped early)."""
        if rows is None:
            return Log(**self.arrays, metadata=metadata)
        return Log(**{k: v[:rows] for k, v in self.arrays.items()}, metadata=metadata)


def _rows(steps: int, sizes: dict[str, int]) -> dict[str, np.ndarray]:
    """The log's arrays of ``steps`` rows, filled with each column's default."""
    arrays: dict[str, np.ndarray] = {}
    for name, (width, dtype, fill) in COLUMNS.items():
        shape = (steps,) if width is None else (steps, sizes.get(str(width), width))
        arrays[name] = np.full(shape, fill, dtype=dtype)  # type: ignore[call-overload]
    return arrays


def _check_fits(steps: int, one_row: dict[str, np.ndarray]) -> None:
    """Raise :class:`InvalidArgument` (``duration``) if the log of ``steps`` rows (each as
    ``one_row``) would take more than half of this machine's memory (a 1e5 s run at 1 kHz
    wants 60 GiB: unchecked, it would be allocated, and swap, without a word)."""
    size = steps * sum(array.nbytes for array in one_row.values())
    memory = _physical_memory()
    if memory is not None and size > 0.5 * memory:
        raise InvalidArgument(
            "duration",
            f"a run whose log fits in half this machine's memory ({memory / 2**30:.3g} GiB)",
            f"{steps} steps: a log of {size / 2**30:.3g} GiB",
        )


def _physical_memory() -> int | None:
    """This machine's physical memory [bytes], where the OS tells (else ``None``)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def _npz_path(path: Path) -> Path:
    """Where :func:`numpy.savez_compressed` writes ``path``: ``.npz`` appended if missing."""
    return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")


def _magic(path: Path) -> bytes:
    """The first two bytes of a file (``PK`` for the zip archive of an ``.npz``)."""
    with path.open("rb") as file:
        return file.read(2)


def open_records(folder: str | Path, mode: Literal["r", "r+"] = "r") -> tuple[Any, dict[str, Any]]:
    """The records of a stream (memory-mapped, ``mode`` ``"r"`` or ``"r+"``) and its header.

    A record cut short by a killed process is left out."""
    folder = Path(folder).expanduser()
    try:
        header = json.loads((folder / HEADER).read_text())
        dtype = np.dtype([tuple(field) for field in header["dtype"]])
    except (OSError, KeyError, ValueError, TypeError) as error:
        raise InvalidArgument(
            "path", "a log stream folder (header.json, rows.bin)", f"{folder}: {error}"
        ) from error
    rows = folder / ROWS
    if not rows.exists():
        raise InvalidArgument(
            "path", "a log stream folder (header.json, rows.bin)", f"{folder}: no {ROWS}"
        )
    count = rows.stat().st_size // dtype.itemsize
    if count == 0:
        return np.zeros(0, dtype=dtype), header
    return np.memmap(rows, dtype=dtype, mode=mode, shape=(count,)), header


def load_stream(folder: str | Path) -> Log:
    """The :class:`~adaptive_interaction.simulation.Log` of a stream (its columns views of
    the memory-mapped file; the live columns are in ``metadata["live"]`` as their names,
    read with :func:`live_columns`)."""
    records, header = open_records(folder)
    try:
        arrays = {name: records[name] for name in LOG_ARRAYS}
        metadata = {**header["metadata"], "live": list(LIVE_COLUMNS)}
    except (KeyError, ValueError, TypeError) as error:
        raise InvalidArgument(
            "path", "a log stream folder (header.json, rows.bin)", f"{folder}: {error!r}"
        ) from error
    return Log(**arrays, metadata=metadata)


def live_columns(folder: str | Path) -> dict[str, np.ndarray]:
    """The columns of :data:`LIVE_COLUMNS` of a stream (views of the mapped file)."""
    records, _ = open_records(folder)
    return {name: records[name] for name in LIVE_COLUMNS}
