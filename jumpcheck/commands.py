"""What the commands do, given plain request objects (the click layer only fills these in).

Each ``execute_*`` writes to the streams it is given and returns the exit code
(SPEC §8). Configuration is read here: the library itself never reads it.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TextIO

from .config import Config, discover, load
from .errors import JumpcheckError
from .report import EXIT_INPUT, EXIT_OK, InputError

if TYPE_CHECKING:
    from .engine import Options


@dataclass(frozen=True)
class CheckRequest:
    """What decides the checks; ``None`` or empty leaves a setting to the configuration."""

    rtol: float | None = None
    atol: float | None = None
    expect: Mapping[str, list[float]] = field(default_factory=dict)
    skip: tuple[str, ...] = ()
    only: tuple[str, ...] = ()
    boosts: tuple[tuple[float, float, float], ...] = ()
    #: an explicit configuration file; otherwise one is looked for (unless no_config)
    config: str | None = None
    no_config: bool = False
    #: fit settings for field documents (jumpcheck.extract.Settings; None: the defaults)
    extraction: Any = None


@dataclass(frozen=True)
class ValidateRequest:
    paths: tuple[str, ...]
    checks: CheckRequest = field(default_factory=CheckRequest)
    #: None: the configuration's format, else text
    format: str | None = None
    output: str | None = None
    per_sample: bool = False
    jobs: int = 1
    quiet: bool = False
    color: str = "auto"


@dataclass(frozen=True)
class PlotRequest:
    path: str
    output: str
    checks: CheckRequest = field(default_factory=CheckRequest)


def configuration(request: CheckRequest) -> Config:
    """The configuration that applies: ``--config FILE``, the discovered one, or none."""
    if request.no_config:
        return Config()
    if request.config is not None:
        return load(request.config)
    return discover()


def options(request: CheckRequest, config: Config, *, per_sample: bool) -> Options:
    """Options from the command line over the configuration (see :mod:`jumpcheck.config`)."""
    from .api import make_options

    return make_options(
        rtol=request.rtol,
        atol=request.atol,
        expect=request.expect,
        skip=request.skip or config.skip or (),
        only=request.only or config.only or (),
        boosts=request.boosts or config.boosts or (),
        per_sample=per_sample,
        config=config.tolerance,
        config_expect=config.expect,
        extraction=request.extraction,
    )


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def use_color(mode: str, stream: TextIO, *, to_file: bool, env: Mapping[str, str]) -> bool:
    """``always``/``never``; ``auto``: a terminal, not a file, and ``NO_COLOR`` unset or empty."""
    if mode == "always":
        return True
    if mode == "never":
        return False
    return not to_file and _isatty(stream) and not env.get("NO_COLOR")


def _print_errors(errors: list[InputError], stderr: TextIO) -> None:
    for error in errors:
        stderr.write(f"{error.source}: {error.message}\n")


def execute_validate(
    request: ValidateRequest,
    stdout: TextIO,
    stderr: TextIO,
    env: Mapping[str, str] = os.environ,
) -> int:
    """Check the request's paths and write the report; the exit code."""
    from . import render
    from .batch import check_batch
    from .render.progress import ProgressBar

    try:
        config = configuration(request.checks)
        fmt = request.format or config.format or "text"
        renderer = render.get(fmt)
        per_sample = request.per_sample or renderer.needs_per_sample
        opts = options(request.checks, config, per_sample=per_sample)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    with ProgressBar(stderr, enabled=not request.quiet and _isatty(stderr)) as bar:
        report = check_batch(request.paths, opts, jobs=request.jobs, progress=bar.update)
    _print_errors(report.errors, stderr)
    render_options = render.RenderOptions(
        per_sample=request.per_sample,
        color=use_color(request.color, stdout, to_file=request.output is not None, env=env),
        quiet=request.quiet,
    )
    if request.output is None:
        renderer.write(report, stdout, render_options)
        return report.exit_code
    from .writers import atomic_open

    try:
        with atomic_open(request.output) as handle:
            renderer.write(report, handle, render_options)
    except OSError as err:
        stderr.write(f"{request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    return report.exit_code


def execute_plot(request: PlotRequest, stderr: TextIO) -> int:
    """Check one document with per-sample values and draw its figure into ``request.output``.

    Exit 0 once the figure is written, whatever the checks say (``validate``
    gives verdicts); 2 for bad input, a bad figure name or no matplotlib.
    """
    from .batch import check_file
    from .render.plot import figure_bytes, figure_format

    try:
        kind = figure_format(request.output)
        config = configuration(request.checks)
        opts = options(request.checks, config, per_sample=True)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    result = check_file(request.path, opts)
    if isinstance(result, InputError):
        _print_errors([result], stderr)
        return EXIT_INPUT
    try:
        data = figure_bytes(result, kind)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    from .writers import atomic_write

    try:
        atomic_write(request.output, data)
    except OSError as err:
        stderr.write(f"{request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    return EXIT_OK
