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
