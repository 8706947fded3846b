"""The exceptions of an SSP package and its runs."""

from __future__ import annotations

from .. import interrupt


class SspError(Exception):
    """A problem with an SSP package or its run, for a one-line message."""


class PartialSystemRun(interrupt.Interrupted):
    """An SSP run stopped by SIGINT/SIGTERM: the rows of the steps completed so far."""

    def __init__(self, signum: int, columns: list, rows: list) -> None:
        super().__init__(signum)
        self.columns, self.rows = columns, rows
