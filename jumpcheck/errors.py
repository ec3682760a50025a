"""The one exception jumpcheck raises for bad input.

A violated jump condition is data (a failing check in the report); a file that
cannot be read or does not follow the format is a :class:`JumpcheckError`,
raised at the reader boundary with the file and the field it concerns.
"""

from __future__ import annotations


class JumpcheckError(Exception):
    """Bad input: names the source file, the field path and what is wrong.

    ``str(err)`` is the one-line message the command line prints:
    ``FILE: FIELD: what is wrong`` (parts that are unknown are left out).
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        super().__init__(message)
        self.message = message
        self.source = source
        self.field = field

    def with_source(self, source: str) -> JumpcheckError:
        """The same error, attributed to ``source`` when it has no source yet."""
        if self.source is None:
            self.source = source
        return self

    def located(self) -> str:
        """``FIELD: what is wrong`` without the file name."""
        return f"{self.field}: {self.message}" if self.field else self.message

    def __str__(self) -> str:
        parts = [p for p in (self.source, self.field) if p]
        return ": ".join([*parts, self.message])
