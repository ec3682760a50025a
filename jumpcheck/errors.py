"""The one exception jumpcheck raises for bad input.

A violated jump condition is data (a failing check in the report); a file that
cannot be read or does not follow the format is a :class:`JumpcheckError`,
raised at the reader boundary with the file and the field it concerns.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType

#: where an internal error should be reported
ISSUES = "https://github.com/jumpcheck/jumpcheck/issues"

_BREAKS = re.compile(r"\s*[\r\n]+\s*")
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def _escaped(text: str) -> str:
    """Control characters (in a file's name, say) shown as escapes: ``\\n``, ``\\x1b``."""
    return _CONTROL.sub(lambda m: repr(m.group(0))[1:-1], text)


def _one_line(text: str) -> str:
    """A message on one line: line breaks (a library's multi-line message) become spaces, other
    control characters are shown as escapes."""
    return _escaped(_BREAKS.sub(" ", text).strip())


class JumpcheckError(Exception):
    """Bad input: names the source file, the field path, the index in it, and what is wrong.

    The location travels as data: ``field`` is a dotted path (``plus.X``) and
    ``index`` the position inside that field's array (``(3, 1)``), so code
    that adds a prefix or a file never parses the message. ``str(err)`` is the
    one-line message the command line prints, ``FILE: FIELD[3][1]: what is
    wrong`` (parts that are unknown are left out).
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        field: str | None = None,
        index: tuple[int, ...] = (),
    ) -> None:
        message = _one_line(message)
        super().__init__(message)
        self.message = message
        self.source = source
        self.field = field
        self.index = tuple(int(i) for i in index)

    @property
    def location(self) -> str | None:
        """``field[3][1]``: the field path with the index, or None when neither is known."""
        where = (self.field or "") + "".join(f"[{i}]" for i in self.index)
        return where or None

    def with_source(self, source: str) -> JumpcheckError:
        """The same error, attributed to ``source`` when it has no source yet."""
        if self.source is None:
            self.source = source
        return self

    def within(self, field: str) -> JumpcheckError:
        """The same error located inside ``field``: ``plus`` + ``X`` is ``plus.X``.

        An error raised about a value (an array's entry, with an index but no
        field yet) becomes an error of the field that holds it.
        """
        self.field = f"{field}.{self.field}" if self.field else field
        return self

    def located(self) -> str:
        """``FIELD[i]: what is wrong`` without the file name."""
        where = self.location
        return f"{where}: {self.message}" if where else self.message

    def __str__(self) -> str:
        parts = [_escaped(p) for p in (self.source, self.location) if p]
        return ": ".join([*parts, self.message])


class MissingExtra(JumpcheckError, ImportError):
    """A feature needs an optional dependency that is not installed: one line naming the extra
    (``models need sympy: pip install "jumpcheck[models]"``). It is a JumpcheckError (exit 2 on
    the command line) and an ImportError (``from jumpcheck.lagrangian import Model`` fails as
    an import)."""


def require(
    module: str, extra: str, needs: str, *, source: str | None = None, field: str | None = None
) -> ModuleType:
    """Import ``module`` (the top-level name of an optional dependency) and return it, or raise
    :class:`MissingExtra`: ``{needs}: pip install "jumpcheck[{extra}]"`` (``needs``: "models
    need sympy")."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtra(f'{needs}: pip install "jumpcheck[{extra}]"', source=source, field=field) from None


def internal(err: BaseException, source: str | None = None) -> JumpcheckError:
    """An unexpected exception as the one error type: a bug in jumpcheck, to be reported."""
    text = " ".join(str(err).split())
    if len(text) > 160:
        text = text[:157] + "..."
    where = f"{type(err).__name__}: {text}" if text else type(err).__name__
    return JumpcheckError(f"internal error ({where}); please report it at {ISSUES}", source=source)


@contextmanager
def internal_errors(source: str | None = None) -> Iterator[None]:
    """Let only JumpcheckError out: any other exception becomes an internal-error JumpcheckError
    (MemoryError and RecursionError included; KeyboardInterrupt and SystemExit pass)."""
    try:
        yield
    except JumpcheckError:
        raise
    except Exception as err:
        raise internal(err, source) from err


__all__ = [
    "ISSUES",
    "JumpcheckError",
    "MissingExtra",
    "internal",
    "internal_errors",
    "require",
]
