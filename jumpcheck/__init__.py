"""jumpcheck: check jump conditions at moving discontinuities in thin bodies.

>>> import jumpcheck
>>> report = jumpcheck.check("samples/string-cayley.json")   # doctest: +SKIP
>>> report.passed, report.cases[0].supplies["E"].mean          # doctest: +SKIP
>>> jumpcheck.check({"jumpcheck": 1, "kind": "jump", ...})       # doctest: +SKIP
>>> jumpcheck.extract("fields.h5", {"window": 20}).tree          # doctest: +SKIP
>>> jumpcheck.converge(["n100.npz", "n200.npz", "n400.npz"], expect={"E": 0.5})  # doctest: +SKIP

The command line (``jumpcheck validate``) and the renderers are loaded only
when used: importing jumpcheck imports neither click nor rich.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from . import _aliases, _presenter
from ._version import __version__
from .errors import JumpcheckError

_aliases.install()  # the old path jumpcheck.extract.* (now jumpcheck.extraction), for one release


def _present(report: Any, fmt: str) -> str:
    """str(report) and a notebook's HTML: the renderers, imported at first use (they build on
    jumpcheck.report, which therefore cannot import them)."""
    import importlib

    text: str = importlib.import_module(".render", __name__).present(report, fmt)
    return text


_presenter.install(_present)

__all__ = [
    "JumpcheckError",
    "Report",
    "__version__",
    "check",
    "check_many",
    "check_record",
    "converge",
    "extract",
    "load",
]

if TYPE_CHECKING:
    from .api import check, check_many, extract
    from .documents import load
    from .records import check_record
    from .report import Report
    from .resolution import converge

_LAZY = {
    "check": "api",
    "check_many": "api",
    "check_record": "records",
    "extract": "api",
    "load": "documents",
    "Report": "report",
    "converge": "resolution",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'jumpcheck' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
