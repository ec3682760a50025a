"""The command line: click parses the options into a request of :mod:`jumpcheck.commands`,
whose ``execute_*`` does the work and returns the exit code.

Nothing here computes, reads, writes or formats; values are parsed by the
same functions the library and the configuration use (:mod:`jumpcheck.quantities`).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

import click

from ._version import __version__
from .errors import JumpcheckError
from .report import EXIT_INPUT

if TYPE_CHECKING:
    from .commands import CheckRequest
    from .extraction import Settings

#: a click command that a shared group of options decorates
_F = TypeVar("_F", bound=Callable[..., Any])

EPILOG_VALIDATE = """\b
Examples:
  jumpcheck validate samples/string-cayley.json
  jumpcheck validate samples/ --format json -o report.json
  jumpcheck validate 'runs/**/*.npz' -j 0 --quiet
  jumpcheck validate run.npz --expect P=0,E=0 --rtol 1e-6
  jumpcheck validate kink.json --boost 10,0,0 --skip mass --per-sample
  jumpcheck validate out/ --format junit -o jumpcheck.xml
  cat case.json | jumpcheck validate -

\b
PATH may be a file (JSON, NPZ, HDF5, netCDF), a Zarr store (*.zarr), a
group of a file (run.h5::/group), a directory (every document below it) or a
glob pattern ('**' for any depth; quote it). Settings also come from
[tool.jumpcheck] in pyproject.toml or from jumpcheck.toml (see --config).

\b
Supplies: P is the momentum jump (F_ext = -P is the external force on the
body); E > 0 is power taken out of the body at the discontinuity; A = W - P·V
is the power absorbed by the agent (--agent) and G = A/|s0_dot| the energy
release rate. See: jumpcheck equations.

\b
Exit codes: 0 every check passed; 1 a check failed; 2 bad input or
command line; 3 nothing failed but a check was inconclusive.

\b
Documents with body "model" are checked with the conditions derived from
their model: a built-in model they name, or --model PATH (see: jumpcheck
equations --model PATH).

\b
Field documents (kind "fields") are extracted on the fly; --degree,
--window, --gap, --frames, --time-degree, --time-window set the fits.
"""

EPILOG_PLOT = """\b
Examples:
  jumpcheck plot samples/string-bad-compatibility.json -o bad.png
  jumpcheck plot run.npz --expect P=0,E=0 -o run.svg
  jumpcheck plot samples/fields-string-fold-noisy.npz --frame 20 -o frame.png
  jumpcheck plot a.json b.npz samples/ -o summary.png

\b
One document: its supplies (with their ±3δ bands on extracted data, the
declared values and their tolerance) and each check's scaled residual
against rtol. --frame K: how frame K of a field document was extracted (the
nodes, the one-sided fits, the windows and the plateau scans). Several
PATHs, a directory, a pattern or --summary: each file's worst scaled
residual per check against its tolerance.

\b
Needs matplotlib: pip install "jumpcheck[plot]". Exits 0 once the figure
is written (use validate for the verdict), 2 for bad input (a summary is
still written, listing the unreadable files).
"""


EPILOG_EXTRACT = """\b
Examples:
  jumpcheck extract run.npz -o jumps.npz
  jumpcheck extract run.npz --window 20 --gap 5 --degree 1 -o jumps.json
  jumpcheck extract run.npz --frames 44:302 | jumpcheck validate - --expect P=0,E=0
  jumpcheck extract run.npz -o - --format npz | jumpcheck validate -
  jumpcheck extract sim.nc --map X=position,X_t=velocity,sigma=tension,mu=0.08 -o run.h5
  jumpcheck extract traj.h5::/particles/chain --map mu=0.08 -o jumps.zarr
  jumpcheck extract --model hardening.py run.npz -o jumps.npz   (body "model")
"""


def _stacked(command: _F, decorators: Sequence[Callable[[_F], _F]]) -> _F:
    """``command`` under ``decorators`` as if written above it in this order (``--help`` lists
    the options in it)."""
    for decorate in reversed(decorators):
        command = decorate(command)
    return command


def _extraction_options(command: _F) -> _F:
    """The fit settings of field extraction (jumpcheck.extraction.Settings)."""
    count = click.IntRange(min=0)
    options = [
        click.option(
            "--degree",
            type=count,
            help="Degree of the fits in s (default: chosen per side and block of frames); a sheet's: "
            "total degree in (λ, t) (default 2).",
        ),
        click.option(
            "--window",
            type=count,
            help="Nodes per one-sided window (default: chosen from the data); a sheet's: window "
            "radius in node spacings (default: per point, 8 nodes per term of the fit on each side).",
        ),
        click.option(
            "--gap",
            type=count,
            help="Nodes left out next to the discontinuity (default: chosen from the data); a sheet's: "
            "node spacings (default 0).",
        ),
        click.option("--frames", metavar="START:STOP[:STEP]", help="Frames to extract (default all)."),
        click.option("--time-degree", type=count, help="Degree of the fits in t (default 4; a sheet's 2)."),
        click.option(
            "--time-window", type=count, help="Frames per time window, odd (default 15; a sheet's 5)."
        ),
        click.option(
            "--block",
            type=click.IntRange(min=1),
            help="Frames per block of the adaptive choice (default 32; not for sheets).",
        ),
    ]
    return _stacked(command, options)


def _settings(
    degree: int | None,
    window: int | None,
    gap: int | None,
    frames: str | None,
    time_degree: int | None,
    time_window: int | None,
    block: int | None,
) -> Settings | None:
    """The fit settings given on the command line; None when none is (the defaults: a jump
    document's check then never imports the extraction)."""
    if all(v is None for v in (degree, window, gap, frames, time_degree, time_window, block)):
        return None
    from .extraction import Settings, parse_frames

    return Settings(
        degree=degree,
        window=window,
        gap=gap,
        frames=parse_frames(frames) if frames is not None else None,
        time_degree=time_degree,
        time_window=time_window,
        block=block,
    )


def _bad_parameter(err: JumpcheckError) -> click.BadParameter:
    return click.BadParameter(err.message)


def _parse_expect(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]) -> dict[str, Any]:
    """``--expect P=0,E=0`` / ``P=1,2,3`` (repeatable) -> declared supplies, by name."""
    if not values:
        return {}
    from .api import declarable_supplies
    from .quantities import parse_declarations

    try:
        return parse_declarations(values, declarable_supplies(), field="--expect")
    except JumpcheckError as err:
        raise click.BadParameter(err.located().removeprefix("--expect").lstrip(".: ")) from None


def _parse_map(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]) -> dict[str, str | float]:
    """``--map X=position,X_t=velocity,sigma=tension`` (repeatable) -> {role: name}."""
    if not values:
        return {}
    from .containers._layout import parse_mapping

    try:
        return parse_mapping(list(values), field="--map")
    except JumpcheckError as err:
        raise click.BadParameter(err.located().removeprefix("--map").lstrip(".: ")) from None


_MAP_HELP = (
    "For files in other layouts (HDF5, Zarr, netCDF): which arrays are the field document's "
    "roles, and which dimensions are time, node, component, link: "
    "X=position,X_t=velocity,sigma=tension,mu=0.08 (repeatable)."
)


def _map_option(command: _F) -> _F:
    return click.option(
        "--map", "mapping", multiple=True, callback=_parse_map, metavar="ROLE=NAME,..", help=_MAP_HELP
    )(command)


def _parse_boost(
    ctx: click.Context, param: click.Parameter, values: tuple[str, ...]
) -> tuple[tuple[float, float, float], ...]:
    from .quantities import parse_boosts

    try:
        return parse_boosts(values, field="--boost")
    except JumpcheckError as err:
        raise _bad_parameter(err) from None


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "-V", "--version", prog_name="jumpcheck")
def main() -> None:
    """Check jump conditions at moving discontinuities in strings, sheets and elastica.

    \b
    jumpcheck validate PATH...    check jump-state or field documents (JSON, NPZ, HDF5, Zarr, netCDF)
    jumpcheck plot PATH... -o FIG draw a document, a frame of a field document, or a batch
    jumpcheck extract FIELDS      one-sided limits with uncertainties from raw fields
    jumpcheck converge RUN...     a resolution series: observed order, Richardson, GCI, verdict
    jumpcheck record mujoco M S   a simulator's saved run as a field document
    jumpcheck equations [BODY]    the equations and their check ids (--model: derived)
    jumpcheck sample NAME         write a built-in exact solution
    jumpcheck schema              the JSON Schema of the input format
    """


def _format_choices() -> list[str]:
    from .render import RENDERERS

    return list(RENDERERS)


def _check_ids(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]) -> tuple[str, ...]:
    if not values:
        return values
    from .api import known_check_ids
    from .quantities import check_ids

    known = known_check_ids()
    try:
        return tuple(check_ids([v], known, field=param.name)[0] for v in values)
    except JumpcheckError as err:
        raise click.BadParameter(f"{err.message} (known: {', '.join(sorted(known))})") from None


def _check_options(command: _F) -> _F:
    """The options that decide the checks, shared by validate and plot (in --help in this order)."""
    return _stacked(
        command,
        [_tolerance_options, _declaration_options, _policy_options, _selection_options, _settings_options],
    )


def _tolerance_options(command: _F) -> _F:
    """The tolerances of the checks."""
    return _stacked(
        command,
        [
            click.option("--rtol", type=click.FloatRange(min=0), help="Relative tolerance (default 1e-9)."),
            click.option("--atol", type=click.FloatRange(min=0), help="Absolute tolerance (default 1e-12)."),
        ],
    )


def _declaration_options(command: _F) -> _F:
    """What the user declares of the discontinuity: boosts, supplies, the agent, passivity."""
    return _stacked(
        command,
        [
            click.option(
                "--boost",
                multiple=True,
                callback=_parse_boost,
                metavar="CX,CY,CZ",
                help="An extra Galilean boost velocity (repeatable).",
            ),
            click.option(
                "--expect",
                multiple=True,
                callback=_parse_expect,
                metavar="P=..,E=..",
                help="Declare supplies, e.g. P=0,E=0 (a free discontinuity) or P=0,0,1.",
            ),
            click.option(
                "--agent",
                callback=_parse_agent,
                metavar="NAME|VX,VY,VZ",
                help="Who applies -P, for A and G: plus or minus (that side's material: a table, a "
                "heap, a substrate), mean, discontinuity, or its velocity; for a sheet tip also "
                "tip, arm:NAME (that arm's material) or contour-mean. Default: the file's "
                "jump.agent (tip.agent), else the reservoir side, else mean (a tip: tip).",
            ),
            click.option(
                "--passive",
                is_flag=True,
                help="The discontinuity is passive: check that it absorbs power (A >= 0).",
            ),
        ],
    )


def _policy_options(command: _F) -> _F:
    """How strictly and over what the checks are judged: --strict, --over, --invariance."""
    return _stacked(
        command,
        [
            click.option(
                "--strict",
                is_flag=True,
                default=None,
                help="Documents may not loosen tolerances (their tolerance block only tightens) "
                "or bring their own uncertainties.",
            ),
            click.option(
                "--over",
                type=click.Choice(["sample", "record"]),
                help="record: compare declared supplies by their record means (equivalence "
                "within tau, with statistical and systematic errors) and fail a per-frame check "
                "only on statistical evidence; sample: every sample decides. Default: record for "
                "documents extracted from fields, sample otherwise.",
            ),
            click.option(
                "--invariance",
                type=click.Choice(["sampled", "all"]),
                help="Boost fixed blocks and each block's worst mass samples (sampled, the "
                "default), or every sample.",
            ),
        ],
    )


def _selection_options(command: _F) -> _F:
    """Which checks run (--skip, --only) and the model that may define them."""
    return _stacked(
        command,
        [
            click.option(
                "--skip",
                multiple=True,
                callback=_check_ids,
                metavar="ID",
                help="Do not run this check (repeatable).",
            ),
            click.option(
                "--only",
                multiple=True,
                callback=_check_ids,
                metavar="ID",
                help="Run only this check (repeatable).",
            ),
            click.option(
                "--model",
                callback=_use_model,
                is_eager=True,  # loaded first: --skip, --only and --expect may name its checks, supplies
                metavar="PATH|NAME",
                help="The model of documents with body 'model': a model file (trusted code: it is "
                "imported) or a built-in model (string, elastica, extensible-string).",
            ),
        ],
    )


def _settings_options(command: _F) -> _F:
    """Where settings come from: a config file, none, or --map."""
    return _stacked(
        command,
        [
            click.option(
                "--config",
                "config",
                type=click.Path(dir_okay=False),
                help="Read settings from this TOML file (pyproject.toml: its [tool.jumpcheck]).",
            ),
            click.option("--no-config", is_flag=True, help="Ignore pyproject.toml and jumpcheck.toml."),
            _map_option,
        ],
    )


def _check_request(
    rtol: float | None,
    atol: float | None,
    boost: tuple[tuple[float, float, float], ...],
    expect: dict[str, Any],
    skip: tuple[str, ...],
    only: tuple[str, ...],
    agent: Any,
    passive: bool,
    strict: bool,
    over: str | None,
    invariance: str | None,
    model: str | None,
    config: str | None,
    no_config: bool,
    mapping: dict[str, str | float],
    **fits: Any,
) -> CheckRequest:
    from .commands import CheckRequest

    if config is not None and no_config:
        raise click.UsageError("--config and --no-config exclude each other")
    try:
        extraction = _settings(**fits)
    except JumpcheckError as err:
        raise click.UsageError(str(err)) from None
    return CheckRequest(
        rtol=rtol,
        atol=atol,
        expect=expect,
        skip=skip,
        only=only,
        boosts=boost,
        agent=agent,
        passive=passive or None,
        strict=strict,
        over=over,
        invariance=invariance,
        config=config,
        no_config=no_config,
        extraction=extraction,
        model=model,
        mapping=mapping,
    )


def _use_model(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    """Register the model before the other options are parsed (they may name its checks and
    supplies); a model that cannot be loaded is reported by the command, in one line."""
    if value is None:
        return None
    from .commands import use_model

    try:
        use_model(value)
    except JumpcheckError:
        pass
    return value


def _parse_agent(ctx: click.Context, param: click.Parameter, value: str | None) -> Any:
    if value is None:
        return None
    from .quantities import parse_agent

    try:
        return parse_agent(value, field="--agent")
    except JumpcheckError as err:
        raise _bad_parameter(err) from None


@main.command(epilog=EPILOG_VALIDATE)
@click.argument("paths", nargs=-1, required=True)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(_format_choices()),
    help="Report format (default: the configuration's, else text).",
)
@click.option(
    "-o", "--output", type=click.Path(dir_okay=False), help="Write the report to this file (atomically)."
)
@click.option(
    "--per-sample",
    is_flag=True,
    help="JSON, JSON Lines: per-sample values of every check and supply (CSV always has "
    "them); text: the worst samples of each check that did not pass.",
)
@click.option(
    "--inconclusive",
    "inconclusive",
    type=click.Choice(["pass", "fail", "warn"]),
    help="What an inconclusive verdict (exit 3 by default) makes of the exit code: pass "
    "(0), fail (1), or warn (0, and a line on stderr).",
)
@click.option(
    "-j",
    "--jobs",
    type=click.IntRange(min=0),
    default=1,
    show_default=True,
    help="Worker processes (0: one per CPU).",
)
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    help="Check each file as one task on the Dask cluster of this scheduler "
    "(tcp://host:8786; jumpcheck[dask]). The report is a serial run's.",
)
@click.option("-q", "--quiet", is_flag=True, help="Text: only failures and the summary. No progress bar.")
@click.option(
    "--color",
    type=click.Choice(["auto", "always", "never"]),
    default="auto",
    show_default=True,
    help="Colour the text report (auto: on a terminal, unless NO_COLOR).",
)
@_check_options
@_extraction_options
def validate(
    paths: tuple[str, ...],
    fmt: str,
    output: str | None,
    per_sample: bool,
    inconclusive: str | None,
    jobs: int,
    scheduler: str | None,
    quiet: bool,
    color: str,
    **checks: Any,
) -> None:
    """Check the jump conditions of each PATH (JSON, NPZ, HDF5, Zarr, netCDF; '-' reads standard input)."""
    from .commands import ValidateRequest, execute_validate

    request = ValidateRequest(
        paths=paths,
        checks=_check_request(**checks),
        format=fmt,
        output=output,
        per_sample=per_sample,
        jobs=jobs,
        scheduler=scheduler,
        quiet=quiet,
        color=color,
        inconclusive=inconclusive,
    )
    sys.exit(execute_validate(request, sys.stdout, sys.stderr))


@main.command(epilog=EPILOG_PLOT)
@click.argument("paths", nargs=-1, required=True)
@click.option(
    "-o", "--output", required=True, type=click.Path(dir_okay=False), help="The figure (.png, .svg or .pdf)."
)
@click.option(
    "--frame",
    type=int,
    metavar="K",
    help="Draw frame K of a field document's extraction (an index into its record; "
    "negative counts from the end).",
)
@click.option(
    "--summary",
    is_flag=True,
    help="Draw the summary of the files even for one PATH (several PATHs, a directory "
    "or a pattern always give it).",
)
@click.option(
    "-j",
    "--jobs",
    type=click.IntRange(min=0),
    default=1,
    show_default=True,
    help="Worker processes for a summary (0: one per CPU).",
)
@_check_options
@_extraction_options
def plot(
    paths: tuple[str, ...], output: str, frame: int | None, summary: bool, jobs: int, **checks: Any
) -> None:
    """Draw PATH's supplies and each check's scaled residual against its tolerance; a frame of
    a field document (--frame); or a summary of several files."""
    from .commands import PlotRequest, execute_plot

    request = PlotRequest(
        paths=paths, output=output, checks=_check_request(**checks), frame=frame, summary=summary, jobs=jobs
    )
    sys.exit(execute_plot(request, sys.stderr))


@main.command(epilog=EPILOG_EXTRACT)
@click.argument("path", type=click.Path(allow_dash=True))
@click.option(
    "-o",
    "--output",
    type=click.Path(writable=True, allow_dash=True),
    help="Write the jump document here (.json, .npz, .h5, .zarr, .nc; '-' or none: standard output).",
)
@click.option(
    "--format",
    "fmt",
    metavar="CONTAINER",
    help="json, npz, hdf5 or netcdf (default: the suffix of -o; JSON on standard output).",
)
@_map_option
@click.option(
    "--config",
    "config",
    type=click.Path(dir_okay=False),
    help="Read the map from this TOML file (pyproject.toml: its [tool.jumpcheck]).",
)
@click.option("--no-config", is_flag=True, help="Ignore pyproject.toml and jumpcheck.toml.")
@click.option(
    "--model",
    metavar="PATH|NAME",
    help="The model of field documents with body 'model': a model file (trusted code: it is "
    "imported) or a built-in model (string, elastica, extensible-string).",
)
@_extraction_options
def extract(
    path: str,
    output: str | None,
    fmt: str | None,
    mapping: dict[str, str | float],
    config: str | None,
    no_config: bool,
    model: str | None,
    **fits: Any,
) -> None:
    """Estimate one-sided limits, with uncertainties, from the field document PATH.

    The result is a jump-state document whose sides carry an 'uncertainty'
    block, with the settings, the frames used and skipped and the track
    recorded under 'extraction'.
    """
    from .commands import ExtractRequest, execute_extract

    try:
        settings = _settings(**fits)
    except JumpcheckError as err:
        raise click.UsageError(str(err)) from None
    if config is not None and no_config:
        raise click.UsageError("--config and --no-config exclude each other")
    request = ExtractRequest(
        path=path,
        settings=settings,
        output=output,
        mapping=mapping,
        config=config,
        no_config=no_config,
        format=fmt,
        model=model,
    )
    sys.exit(execute_extract(request, sys.stdout, sys.stderr))


EPILOG_CONVERGE = """\b
Examples:
  jumpcheck converge run-n100.npz run-n200.npz run-n400.npz --expect P=0,E=0
  jumpcheck converge samples/fields-string-lariat-n{100,200,400}.npz
  jumpcheck converge fine.npz coarse.npz --order 2 --expect E=0.5
  jumpcheck converge j1.json j2.json j3.json --h 0.005,0.01,0.02 --format json -o series.json
  jumpcheck converge a.npz b.npz c.npz --nodes 1000,500,250 --rtol 0.02

\b
Each RUN is a field document (extracted first, with the fit options below)
or a jump document; all of one problem (body, params, length). The
resolution is each field document's node spacing, or --h / --nodes (a jump
document records none). From the record means of the three finest runs:
the observed order p (Celik et al. 2008, any refinement ratios), the
Richardson-extrapolated supply, GCI_fine (Roache, Fs = 1.25; two runs: Fs = 3
with --order), the asymptotic-range indicator, oscillation. Declared
supplies (--expect, or the documents') are judged on the extrapolated value:
pass when |q - q_declared| + k·u <= tau, fail when |q - q_declared| - k·u >
tau, else inconclusive; u = sqrt(GCI^2 + standard error^2), tau = atol +
rtol · the supply's scale (rtol: --rtol, else the document's, else 0.05).

\b
Exit codes: 0 every verdict passed (or nothing was declared); 1 a verdict
failed; 2 bad input or command line; 3 nothing failed but a verdict was
inconclusive.
"""


def _numbers(kind: type[float] | type[int]) -> Callable[[click.Context, click.Parameter, str | None], Any]:
    def parse(ctx: click.Context, param: click.Parameter, value: str | None) -> tuple[Any, ...] | None:
        if value is None:
            return None
        try:
            return tuple(kind(v) for v in value.split(",") if v.strip())
        except ValueError:
            raise click.BadParameter(f"expected comma-separated numbers, got {value!r}") from None

    return parse


@main.command(epilog=EPILOG_CONVERGE)
@click.argument("paths", nargs=-1, required=True, metavar="RUN...")
@click.option(
    "--h",
    "--spacing",
    "h",
    callback=_numbers(float),
    metavar="H1,H2,..",
    help="The node spacing of each run, in the order given (default: from fields.s).",
)
@click.option(
    "--nodes",
    callback=_numbers(int),
    metavar="N1,N2,..",
    help="The node count of each run (grids of one length: h = 1/(N - 1)).",
)
@click.option(
    "--order",
    type=click.FloatRange(min=0, min_open=True),
    help="The formal order: assumed with two runs (Fs = 3); with three or more it judges "
    "the asymptotic range.",
)
@click.option(
    "--expect",
    multiple=True,
    callback=_parse_expect,
    metavar="P=..,E=..",
    help="Declare supplies (over the documents' own), e.g. P=0,E=0.",
)
@click.option(
    "--rtol",
    type=click.FloatRange(min=0),
    help="Tolerance, a fraction of the supply's scale (default: the document's, else 0.05).",
)
@click.option(
    "--atol", type=click.FloatRange(min=0), help="Absolute tolerance (default: the document's, else 1e-12)."
)
@click.option(
    "-k",
    "--coverage",
    type=click.FloatRange(min=0),
    default=3.0,
    show_default=True,
    help="Coverage k of the equivalence rule.",
)
@click.option(
    "--agent",
    callback=_parse_agent,
    metavar="NAME|VX,VY,VZ",
    help="Who applies -P, for A and G (as for validate).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["text", "json"]),
    default="text",
    show_default=True,
    help="Report format.",
)
@click.option(
    "-o", "--output", type=click.Path(dir_okay=False), help="Write the report to this file (atomically)."
)
@click.option(
    "--color",
    type=click.Choice(["auto", "always", "never"]),
    default="auto",
    show_default=True,
    help="Colour the text report (auto: on a terminal, unless NO_COLOR).",
)
@click.option(
    "--inconclusive",
    "inconclusive",
    type=click.Choice(["pass", "fail", "warn"]),
    help="What an inconclusive verdict (exit 3 by default) makes of the exit code: pass "
    "(0), fail (1), or warn (0, and a line on stderr).",
)
@click.option(
    "--model",
    metavar="PATH|NAME",
    help="The model of documents with body 'model' (a model file is trusted code: it is imported).",
)
@_map_option
@_extraction_options
def converge(
    paths: tuple[str, ...],
    h: tuple[float, ...] | None,
    nodes: tuple[int, ...] | None,
    order: float | None,
    expect: dict[str, Any],
    rtol: float | None,
    atol: float | None,
    coverage: float,
    agent: Any,
    fmt: str,
    output: str | None,
    color: str,
    inconclusive: str | None,
    model: str | None,
    mapping: dict[str, str | float],
    **fits: Any,
) -> None:
    """Runs of one problem at several resolutions: observed order, Richardson extrapolation,
    grid-convergence index and a verdict on the extrapolated supplies."""
    from .commands import ConvergeRequest, execute_converge

    try:
        extraction = _settings(**fits)
    except JumpcheckError as err:
        raise click.UsageError(str(err)) from None
    request = ConvergeRequest(
        paths=paths,
        h=h,
        nodes=nodes,
        order=order,
        expect=expect,
        rtol=rtol,
        atol=atol,
        coverage=coverage,
        agent=agent,
        extraction=extraction,
        model=model,
        mapping=mapping,
        format=fmt,
        output=output,
        color=color,
        inconclusive=inconclusive,
    )
    sys.exit(execute_converge(request, sys.stdout, sys.stderr))


@main.group()
def record() -> None:
    """Turn a simulator's saved run into a field document (needs the simulator's extra)."""


@record.command("mujoco")
@click.argument("model", type=click.Path(dir_okay=False))
@click.argument("states", type=click.Path(dir_okay=False))
@click.option("--bodies", required=True, help="The chain, root first: a glob ('link*') or NAME,NAME,...")
@click.option("--end", help="A site on the last body at the chain's free end.")
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, writable=True),
    help="Write the field document here (.json, .npz, .h5, .zarr, .nc; default JSON to stdout).",
)
def record_mujoco(model: str, states: str, bodies: str, end: str | None, output: str | None) -> None:
    """Replay STATES (NPZ from mujoco.rollout: state, optional control and control_spec) through MODEL."""
    from .commands import RecordRequest, execute_record_mujoco

    request = RecordRequest(model=model, states=states, bodies=bodies, end=end, output=output)
    sys.exit(execute_record_mujoco(request, sys.stdout, sys.stderr))


@main.command()
@click.argument("body", required=False)
@click.option(
    "--model",
    metavar="PATH|NAME",
    help="The conditions derived from a model file or a built-in model (extensible-string …).",
)
@click.option("--latex", is_flag=True, help="With --model: a LaTeX align block tagged with the check ids.")
def equations(body: str | None, model: str | None, latex: bool) -> None:
    """Print the jump conditions of BODY (string, sheet, elastica; default all) with check ids.

    \b
    Examples:
      jumpcheck equations elastica
      jumpcheck equations --model extensible-string
      jumpcheck equations --model my_rod.py --latex
    """
    from .commands import execute_equations

    sys.exit(execute_equations(body, sys.stdout, sys.stderr, model=model, latex=latex))


@main.command()
@click.argument("name", required=False)
@click.option(
    "-o",
    "--output",
    type=click.Path(writable=True),
    help="File (.json, .npz, .h5, .zarr, .nc), or a folder with --all.",
)
@click.option("--list", "list_", is_flag=True, help="List the built-in samples.")
@click.option("--all", "all_", is_flag=True, help="Write every sample into the folder given by -o.")
def sample(name: str | None, output: str | None, list_: bool, all_: bool) -> None:
    """Write the built-in exact solution NAME (JSON to stdout without -o).

    \b
    Examples:
      jumpcheck sample --list
      jumpcheck sample string-cayley -o cayley.json
      jumpcheck sample --all -o samples/
    """
    from .commands import SampleRequest, execute_sample

    request = SampleRequest(name=name, output=output, list=list_, all=all_)
    sys.exit(execute_sample(request, sys.stdout, sys.stderr))


@main.command()
@click.option(
    "--kind",
    type=click.Choice(["jump", "fields"]),
    default="jump",
    show_default=True,
    help="Jump-state documents, or raw field documents.",
)
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write the schema here.")
@click.option("--model", metavar="PATH|NAME", help="The documents of this model (body 'model').")
def schema(kind: str, output: str | None, model: str | None) -> None:
    """Print the JSON Schema of jump-state (or field) documents.

    \b
    Examples:
      jumpcheck schema -o schemas/jump.schema.json
      jumpcheck schema --kind fields -o schemas/fields.schema.json
      jumpcheck schema --model extensible-string
    """
    from .commands import execute_schema

    sys.exit(execute_schema(kind, output, sys.stdout, sys.stderr, model=model))


def run() -> None:
    """Console entry point: whatever escapes is one line and exit 2, never a traceback (an
    unexpected exception is an internal error, reported as such)."""
    from .errors import internal

    try:
        main(standalone_mode=True)
    except JumpcheckError as err:
        click.echo(f"jumpcheck: {err}", err=True)
        sys.exit(EXIT_INPUT)
    except Exception as err:
        click.echo(f"jumpcheck: {internal(err)}", err=True)
        sys.exit(EXIT_INPUT)


__all__ = [
    "EPILOG_CONVERGE",
    "EPILOG_EXTRACT",
    "EPILOG_PLOT",
    "EPILOG_VALIDATE",
    "converge",
    "equations",
    "extract",
    "main",
    "plot",
    "record",
    "record_mujoco",
    "run",
    "sample",
    "schema",
    "validate",
]
