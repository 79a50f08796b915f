"""The timing a real-time user checks: the step's compute time and the robot's missed cycles.

The robot's clock, not the wall clock, says whether a cycle was missed: a gap of more than
one period between two states means the robot ran a cycle without a fresh command (a
Franka holds the last one, and stops on too many in a row). In the loop the garbage
collector is off (:func:`no_collection`): a collection of the young generation costs tens
of µs at unpredictable cycles, and the step allocates nothing that forms a cycle.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass

import numpy as np

from .._validation import FloatArray


@dataclass(frozen=True)
class TimingReport:
    """A live run's timing.

    Attributes:
        cycles: Control cycles run.
        compute_p50, compute_p99, compute_p999, compute_max: The step's compute time, from
            the state's arrival to the command's write [s].
        missed: Robot cycles without a fresh command (robot-time gaps past one period).
        missed_per_10k: ``missed`` per 10⁴ robot cycles.
        lag_p50, lag_max: Cycles between a command's write and the robot reporting it
            applied (``nan`` where the robot does not report its commanded torque).
    """

    cycles: int
    compute_p50: float
    compute_p99: float
    compute_p999: float
    compute_max: float
    missed: int
    missed_per_10k: float
    lag_p50: float
    lag_max: float

    @classmethod
    def of(
        cls, compute: FloatArray, gaps: FloatArray, period: float, lags: FloatArray | None = None
    ) -> TimingReport:
        """The report of per-cycle compute times [s], robot-time gaps [s] (the first cycle's
        is 0) and command lags [cycles]."""
        compute, gaps = np.asarray(compute, dtype=float), np.asarray(gaps, dtype=float)
        # A gap of k periods (rounded: the robot's clock counts whole periods) misses k − 1.
        missed = int(np.maximum(np.rint(gaps[1:] / period) - 1, 0).sum()) if gaps.size else 0
        robot_cycles = max(1, int(np.rint(gaps.sum() / period)) + 1)
        p50, p99, p999 = np.percentile(compute, [50, 99, 99.9]) if compute.size else (np.nan,) * 3
        lag = np.asarray([] if lags is None else lags, dtype=float)
        lag = lag[np.isfinite(lag)]
        return cls(
            cycles=int(compute.size),
            compute_p50=float(p50),
            compute_p99=float(p99),
            compute_p999=float(p999),
            compute_max=float(compute.max()) if compute.size else float("nan"),
            missed=missed,
            missed_per_10k=1e4 * missed / robot_cycles,
            lag_p50=float(np.median(lag)) if lag.size else float("nan"),
            lag_max=float(lag.max()) if lag.size else float("nan"),
        )

    def as_dict(self) -> dict[str, float]:
        """The report as plain numbers (for ``metrics.json``)."""
        return {key: float(value) for key, value in asdict(self).items()}

    def summary(self) -> str:
        """One line: the compute-time percentiles [µs] and missed cycles."""
        return (
            f"{self.cycles} cycles; step compute p50 {1e6 * self.compute_p50:.0f} µs, p99 "
            f"{1e6 * self.compute_p99:.0f} µs, p99.9 {1e6 * self.compute_p999:.0f} µs, max "
            f"{1e6 * self.compute_max:.0f} µs; missed {self.missed} "
            f"({self.missed_per_10k:.3g} per 10⁴); command lag p50 {self.lag_p50:g}, max "
            f"{self.lag_max:g} cycles"
        )


def command_lags(
    sent: FloatArray, applied: FloatArray, window: int = 5, chunk: int = 100_000
) -> FloatArray:
    """How many cycles old the command the robot reports applying is, per cycle (n,):
    the ``j ≤ window`` whose sent command ``sent[k − j]`` (n, nv) is nearest the reported
    ``applied[k]`` (n, nv) [N m] (``nan`` for the first cycles and where none is within
    1e-6 N m: the robot reports no command, or clips it). ``chunk`` rows at a time (an
    hour's log is millions)."""
    n = len(sent)
    lags = np.full(n, np.nan)
    for begin in range(window, n, chunk):
        stop = min(begin + chunk, n)
        reported = np.asarray(applied[begin:stop], dtype=float)
        errors = np.stack(
            [
                np.abs(reported - np.asarray(sent[begin - j : stop - j], dtype=float)).max(axis=1)
                for j in range(window + 1)
            ]
        )
        best = errors.argmin(axis=0)
        found = errors[best, np.arange(stop - begin)] < 1e-6
        lags[begin:stop] = np.where(found, best, np.nan)
    return lags


@contextmanager
def no_collection() -> Iterator[None]:
    """The garbage collector frozen and off for the loop, back on after."""
    enabled = gc.isenabled()
    gc.collect()
    gc.freeze()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()
