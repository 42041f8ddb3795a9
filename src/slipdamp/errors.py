"""Error types of slipdamp.

Two kinds matter to a user, and they map onto the exit status of the CLI
(docs/config.md):

* :class:`InputError` -- the configuration, a command-line value or an input
  file is wrong.  The CLI prints one line ``error: <key or file>: <reason>``
  and exits with status 2, having written nothing.
* :class:`RunError` -- a valid job failed while running (instability, I/O).
  The CLI prints the reason and exits with status 1.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class SlipdampError(Exception):
    """Base class of every error slipdamp raises on purpose."""


class InputError(SlipdampError, ValueError):
    """Invalid user input; ``where`` names the offending key or file."""

    def __init__(self, where: str, reason: str):
        self.where = where
        self.reason = reason
        super().__init__(f"{where}: {reason}")


class RunError(SlipdampError, RuntimeError):
    """A valid job that could not be completed."""


class RecordWriteError(RunError):
    """The record could not be written (a full disk).  HDF5 cannot close a file
    after a failed write, so the CLI ends the process without its clean-up."""


def closest(word: str, choices: Iterable[str]) -> str | None:
    """The one of ``choices`` closest to a misspelt ``word``, or None if none is close.

    By :func:`difflib.get_close_matches` (similarity ratio at least 0.6), compared
    without regard to case.

    >>> closest("nxx", ["nx", "ny", "nz_per_layer"]), closest("zzz", ["nx"])
    ('nx', None)
    """
    by_lower: dict[str, str] = {}
    for c in choices:
        by_lower.setdefault(str(c).lower(), str(c))
    close = difflib.get_close_matches(str(word).lower(), list(by_lower), n=1, cutoff=0.6)
    return by_lower[close[0]] if close else None


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A suggestion for a misspelt ``word``: ``" (did you mean 'nx'?)"``, or ``""``.

    Parameters
    ----------
    word : str
        What was given (a key, a case name, a mode label, an option value).
    choices : iterable of str
        What is known.

    Returns
    -------
    str
        The clause to append to an error's reason (:func:`closest`), empty when
        nothing is close.

    Examples
    --------
    >>> did_you_mean("nxx", ["nx", "ny", "nz_per_layer"])
    " (did you mean 'nx'?)"
    >>> did_you_mean("Transverse-2O", ["pristine", "transverse-20"])
    " (did you mean 'transverse-20'?)"
    >>> did_you_mean("zzz", ["nx"])
    ''
    """
    c = closest(word, choices)
    return "" if c is None else f" (did you mean {c!r}?)"
