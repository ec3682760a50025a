"""A progress bar on standard error for long batches (rich, like all styled output)."""

from __future__ import annotations

from typing import Any, TextIO

#: batches shorter than this finish too quickly for a bar to help
MIN_FILES = 20


class ProgressBar:
    """``update(done, total)`` draws a transient bar once ``total >= MIN_FILES``.

    ``enabled=False`` (stderr is not a terminal, or ``--quiet``) makes it do
    nothing; ``color=False`` (``--color never``, ``NO_COLOR``) draws it without
    colour or any other style (only the cursor codes that redraw it). The bar is
    refreshed on each update, without a thread of its own, so worker processes are
    never forked while a refresh thread runs.
    """

    def __init__(self, stream: TextIO, *, enabled: bool, color: bool = True) -> None:
        self.stream, self.enabled, self.color = stream, enabled, color
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.stop()

    def update(self, done: int, total: int) -> None:
        if not self.enabled or total < MIN_FILES:
            return
        if self._progress is None:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

            self._progress = Progress(
                "checking",
                BarColumn(),
                MofNCompleteColumn(),
                TimeRemainingColumn(),
                console=Console(
                    file=self.stream,
                    force_terminal=True,
                    color_system="auto" if self.color else None,
                    no_color=not self.color,
                ),
                auto_refresh=False,
                transient=True,
                redirect_stdout=False,
                redirect_stderr=False,
            )
            self._progress.start()
            self._task = self._progress.add_task("checking", total=total)
        self._progress.update(self._task, completed=done, refresh=True)


__all__ = [
    "MIN_FILES",
    "ProgressBar",
]
