"""Input checks shared by the public API (private module).

Each helper returns a clean ``float64`` value or raises
:class:`~adaptive_interaction.errors.InvalidArgument` naming the argument.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidArgument, NonFiniteValue

FloatArray = NDArray[np.float64]
_FLOAT64 = np.dtype(np.float64)


def _describe(value: Any) -> str:
    if isinstance(value, np.ndarray):
        order = "" if value.flags.c_contiguous else ", not C-contiguous"
        return f"array of shape {value.shape} and dtype {value.dtype}{order}"
    return f"{type(value).__name__} {value!r}"


def vector(name: str, value: ArrayLike, size: int) -> FloatArray:
    """Return ``value`` as a finite float vector of length ``size`` (complex, boolean and
    text values are refused: casting would drop the imaginary part, read True as 1 or parse
    the string ``"0.3"``)."""
    kind = np.asarray(value).dtype.kind if value is not None else "O"
    if kind in "cbUS":
        raise InvalidArgument(name, f"a real vector of length {size}", _describe(value))
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidArgument(name, f"a real vector of length {size}", _describe(value)) from error
    if array.shape != (size,):
        raise InvalidArgument(name, f"a vector of shape ({size},)", _describe(value))
    if not np.all(np.isfinite(array)):
        raise NonFiniteValue(name, "finite values", f"{array}")
    return array


def positive_scalar(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite float that is > 0 (or >= 0 with ``allow_zero``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidArgument(name, "a real number", _describe(value))
    number = float(value)
    if not math.isfinite(number):
        raise NonFiniteValue(name, "a finite number", number)
    if number < 0.0 or (number == 0.0 and not allow_zero):
        raise InvalidArgument(name, "a number >= 0" if allow_zero else "a number > 0", number)
    return number


def positive_diagonal(name: str, value: ArrayLike, size: int) -> FloatArray:
    """Return a gain given as a scalar or a diagonal as a positive vector of length ``size``
    (boolean, complex and text values are refused, as by :func:`vector`)."""
    try:
        if isinstance(value, bool) or np.asarray(value).dtype.kind in "cbUS":
            raise TypeError(type(value).__name__)
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidArgument(
            name, f"a positive scalar or a vector of length {size}", _describe(value)
        ) from error
    if array.ndim == 0:
        array = np.full(size, float(array))
    if array.shape != (size,):
        raise InvalidArgument(
            name, f"a positive scalar or a vector of shape ({size},)", _describe(array)
        )
    if not np.all(np.isfinite(array)):
        raise NonFiniteValue(name, "finite values", f"{array}")
    if np.any(array <= 0.0):
        raise InvalidArgument(name, "strictly positive values", f"{array}")
    return array


def output_buffer(name: str, out: Any, shape: tuple[int, ...]) -> FloatArray:
    """Return ``out`` if it can receive a result of ``shape`` in place (C-contiguous
    float64 of exactly that shape), else raise naming ``name``."""
    if (
        not isinstance(out, np.ndarray)
        or out.shape != shape
        or out.dtype != np.float64
        or not out.flags.c_contiguous
    ):
        raise InvalidArgument(
            name, f"a C-contiguous float64 array of shape {shape}", _describe(out)
        )
    return out


def zeroed_buffer(name: str, out: Any, shape: tuple[int, ...]) -> FloatArray:
    """A zeroed C-contiguous float64 array of ``shape``: ``out`` (checked as by
    :func:`output_buffer`, then filled with zeros) or a new one if ``None``."""
    if out is None:
        return np.zeros(shape)
    if not (
        type(out) is np.ndarray
        and out.shape == shape
        and out.dtype == _FLOAT64
        and out.flags.c_contiguous
    ):
        output_buffer(name, out, shape)
    out.fill(0.0)
    return out


def unit_vector(name: str, value: ArrayLike) -> FloatArray:
    """Return a 3-vector normalised to unit length (it must not be zero)."""
    array = vector(name, value, 3)
    norm = float(np.linalg.norm(array))
    if norm < 1e-12:
        raise InvalidArgument(name, "a non-zero 3-vector", f"{array}")
    return array / norm


def integer(name: str, value: Any, *, minimum: int = 0) -> int:
    """``value`` as an ``int`` >= ``minimum``; ``bool`` is refused (``True`` is not a count).

    Raises:
        InvalidArgument: Not an integer (NumPy integers are accepted), or below ``minimum``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InvalidArgument(name, f"an integer >= {minimum}", repr(value))
    if value < minimum:
        raise InvalidArgument(name, f"an integer >= {minimum}", repr(value))
    return int(value)


def check_type(name: str, value: object, kind: type | tuple[type, ...]) -> None:
    """Raise :class:`InvalidArgument` unless ``value`` is a ``kind`` (the first, if several:
    ``"an adaptive_interaction Robot"``, ``"a str"``)."""
    if not isinstance(value, kind):
        expected = kind[0] if isinstance(kind, tuple) else kind
        ours = expected.__module__.split(".")[0] == "adaptive_interaction"
        article = "an" if ours or expected.__name__[0] in "aeiouAEIOU" else "a"
        owner = "adaptive_interaction " if ours else ""
        raise InvalidArgument(name, f"{article} {owner}{expected.__name__}", type(value).__name__)


def two_or_more_dofs(robot_name: str, nv: int) -> None:
    """Refuse a robot with fewer than two degrees of freedom, naming the argument ``robot``:
    Pinocchio returns a one-column matrix (a 1-DOF Jacobian or regressor) as a vector, and
    the laws' shapes do not hold."""
    if nv < 2:
        raise InvalidArgument(
            "robot", "an arm with at least 2 degrees of freedom", f"{robot_name} with nv = {nv}"
        )


def output_file(name: str, path: Any) -> Path:
    """``path`` as a :class:`~pathlib.Path` whose folder exists (created if missing), for
    a writer about to fill it: a finished run is never lost to a folder not made yet.

    Raises:
        InvalidArgument: ``path`` is not a path, or its folder cannot be created (a file
            in the way, no permission).
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise InvalidArgument(name, "a file path (a non-empty str or os.PathLike)", repr(path))
    path = Path(path).expanduser()  # "~/runs/x.npz" is the user's home, not a "~" folder
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        expected = "a file in a folder that can be created"
        raise InvalidArgument(name, expected, f"{path}: {error.strerror}") from error
    return path


def read_only(array: FloatArray) -> FloatArray:
    """``array``, made read-only in place (and returned)."""
    array.flags.writeable = False
    return array


class SetOnce:
    """An attribute its constructor sets and nothing changes after (what it was built
    from): a later assignment raises ``AttributeError`` instead of being silently ignored
    by the parts already built from it."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name, self.slot = name, f"_{name}_set_once"

    def __get__(self, instance: object, owner: type | None = None) -> Any:
        return self if instance is None else getattr(instance, self.slot)

    def __set__(self, instance: object, value: Any) -> None:
        if hasattr(instance, self.slot):
            kind = type(instance).__name__
            raise AttributeError(f"{kind}.{self.name} is fixed when it is made: make a new one")
        setattr(instance, self.slot, value)


class PositiveNumber:
    """An attribute checked by :func:`positive_scalar` whenever it is set (``allow_zero``:
    >= 0), read back as a float; stored as ``_<name>`` for the owner's hot paths."""

    def __init__(self, *, allow_zero: bool = False) -> None:
        self.allow_zero = allow_zero

    def __set_name__(self, owner: type, name: str) -> None:
        self.name, self.slot = name, f"_{name}"

    def __get__(self, instance: object, owner: type | None = None) -> Any:
        return self if instance is None else getattr(instance, self.slot)

    def __set__(self, instance: object, value: Any) -> None:
        setattr(instance, self.slot, positive_scalar(self.name, value, allow_zero=self.allow_zero))
