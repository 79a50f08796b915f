"""Objects whose buffers are views of one another refuse to be copied or pickled.

``copy.deepcopy`` and ``pickle`` turn each NumPy view into an array of its own: the copy of
a controller (or of a log-Cholesky map) would keep writing into arrays that its products no
longer read, and run a wrong law without a word. A copy raises :class:`NotCopyable`
instead; build another object with the same arguments and set its estimates.
"""

from __future__ import annotations

from typing import NoReturn

from .errors import NotCopyable


class ViewsNotCopied:
    """Refuse ``copy.copy``, ``copy.deepcopy`` and ``pickle`` with :class:`NotCopyable`."""

    def _refuse(self) -> NoReturn:
        name = type(self).__name__
        raise NotCopyable(
            f"{name}: its buffers are views of one another, which a copy would make separate "
            "arrays and so run a wrong law; build another with the same arguments (and set "
            "its estimates: theta_hat, h_hat)"
        )

    def __copy__(self) -> NoReturn:
        self._refuse()

    def __deepcopy__(self, memo: dict[int, object]) -> NoReturn:
        self._refuse()

    def __reduce_ex__(self, protocol: object) -> NoReturn:
        self._refuse()
