"""The command line: parse options, call the library, render, set the exit code.

Nothing here computes or formats: options go into a plain
:class:`~jumpcheck.engine.Options`, the library returns a Report, a renderer
from :mod:`jumpcheck.render` formats it.
"""

from __future__ import annotations

import os
import sys

import click

from . import __version__
from .errors import JumpcheckError
from .report import EXIT_INPUT

EPILOG_VALIDATE = """\b
Examples:
  jumpcheck validate samples/string-cayley.json
  jumpcheck validate samples/* --format json > report.json
  jumpcheck validate run.npz --expect P=0,E=0 --rtol 1e-6
  jumpcheck validate kink.json --boost 10,0,0 --skip mass --per-sample
  cat case.json | jumpcheck validate -

\b
Exit codes: 0 every check passed; 1 a check failed; 2 bad input or
command line; 3 nothing failed but a check was inconclusive.

\b
Field documents (kind "fields") are extracted on the fly; --degree,
--window, --gap, --frames, --time-degree, --time-window set the fits.
"""

EPILOG_EXTRACT = """\b
Examples:
  jumpcheck extract run.npz -o jumps.npz
  jumpcheck extract run.npz --window 20 --gap 5 --degree 1 -o jumps.json
  jumpcheck extract run.npz --frames 44:302 | jumpcheck validate - --expect P=0,E=0
"""


def _extraction_options(command):
    """The fit settings of field extraction (jumpcheck.extract.Settings)."""
    count = click.IntRange(min=0)
    options = [
        click.option("--degree", type=count, help="Degree of the fits in s (string 2, elastica 4)."),
        click.option("--window", type=count, help="Nodes per one-sided window (string 16, elastica 14)."),
        click.option("--gap", type=count, help="Nodes left out next to the discontinuity (3, 2)."),
        click.option("--frames", metavar="START:STOP[:STEP]", help="Frames to extract (default all)."),
        click.option("--time-degree", type=count, help="Degree of the fits in t (2, 4)."),
        click.option("--time-window", type=count, help="Frames per time window, odd (13, 15)."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def _settings(degree, window, gap, frames, time_degree, time_window):
    from .extract import Settings, parse_frames

    return Settings(
        degree=degree,
        window=window,
        gap=gap,
        frames=parse_frames(frames) if frames is not None else None,
        time_degree=time_degree,
        time_window=time_window,
    )


def _parse_expect(values: tuple[str, ...]) -> dict[str, list[float]]:
    """``P=0,E=0`` / ``P=1,2,3`` (repeatable) -> {"P": [1, 2, 3], "E": [0]}."""
    out: dict[str, list[float]] = {}
    current = None
    for value in values:
        for token in value.split(","):
            token = token.strip()
            if "=" in token:
                current, _, token = token.partition("=")
                current = current.strip()
                if current not in ("P", "E", "R"):
                    raise click.BadParameter(f"unknown supply {current!r} (use P, E or R)")
                out[current] = []
            if current is None:
                raise click.BadParameter(f"{value!r}: expected NAME=VALUE, e.g. P=0,E=0")
            try:
                out[current].append(float(token))
            except ValueError:
                raise click.BadParameter(f"{value!r}: {token!r} is not a number") from None
    for name, numbers in out.items():
        if name == "E" and len(numbers) != 1:
            raise click.BadParameter(f"E takes one number, got {len(numbers)}")
        if name != "E" and len(numbers) not in (1, 2, 3):
            raise click.BadParameter(f"{name} takes 1 (all components), 2 or 3 numbers")
    return out


def _parse_boost(ctx, param, values: tuple[str, ...]) -> tuple[tuple[float, float, float], ...]:
    boosts = []
    for value in values:
        try:
            parts = [float(p) for p in value.split(",")]
        except ValueError:
            raise click.BadParameter(f"{value!r}: expected CX,CY,CZ numbers") from None
        if len(parts) not in (2, 3):
            raise click.BadParameter(f"{value!r}: expected 2 or 3 components")
        boosts.append((*parts, 0.0)[:3] if len(parts) == 2 else tuple(parts))
    return tuple(boosts)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "-V", "--version", prog_name="jumpcheck")
def main() -> None:
    """Check jump conditions at moving discontinuities in strings, sheets and elastica.

    \b
    jumpcheck validate FILE...    check jump-state or field documents (JSON or NPZ)
    jumpcheck extract FIELDS      one-sided limits with uncertainties from raw fields
    jumpcheck equations [BODY]    the equations and their check ids
    jumpcheck sample NAME         write a built-in exact solution
    jumpcheck schema              the JSON Schema of the input format
    """


def _format_choices() -> list[str]:
    from .render import RENDERERS

    return list(RENDERERS)


@main.command(epilog=EPILOG_VALIDATE)
@click.argument("paths", nargs=-1, required=True, type=click.Path(dir_okay=True, allow_dash=True))
@click.option("--format", "fmt", type=click.Choice(_format_choices()), default="text", show_default=True)
@click.option("--per-sample", is_flag=True, help="Include per-sample values in the report.")
@click.option("--rtol", type=click.FloatRange(min=0), help="Relative tolerance (default 1e-9).")
@click.option("--atol", type=click.FloatRange(min=0), help="Absolute tolerance (default 1e-12).")
@click.option(
    "--boost",
    multiple=True,
    callback=_parse_boost,
    metavar="CX,CY,CZ",
    help="An extra Galilean boost velocity (repeatable).",
)
@click.option(
    "--expect",
    multiple=True,
    metavar="P=..,E=..",
    help="Declare supplies, e.g. P=0,E=0 (a free discontinuity) or P=0,0,1.",
)
@click.option("--skip", multiple=True, metavar="ID", help="Do not run this check (repeatable).")
@click.option("--only", multiple=True, metavar="ID", help="Run only this check (repeatable).")
@click.option("-o", "--output", type=click.Path(dir_okay=False, writable=True), help="Write the report here.")
@click.option("--color/--no-color", default=None, help="Colour the text report (default: on a terminal).")
@_extraction_options
def validate(paths, fmt, per_sample, rtol, atol, boost, expect, skip, only, output, color, **fits):
    """Check the jump conditions of each PATH (JSON or NPZ; '-' reads JSON from stdin)."""
    from . import render
    from .api import check_paths, make_options

    try:
        options = make_options(
            extraction=_settings(**fits),
            rtol=rtol,
            atol=atol,
            expect=_parse_expect(expect),
            skip=skip,
            only=only,
            boosts=boost,
            per_sample=per_sample or render.get(fmt).needs_per_sample,
        )
    except JumpcheckError as err:
        raise click.UsageError(str(err)) from None
    report = check_paths(paths, options)
    for error in report.errors:
        click.echo(f"{error.source}: {error.message}", err=True)
    if color is None:
        color = output is None and sys.stdout.isatty() and "NO_COLOR" not in os.environ
    text = render.get(fmt).render(report, per_sample=per_sample, color=color)
    if output:
        from .writers import atomic_write

        atomic_write(output, text.encode())
    else:
        click.echo(text, nl=False)
    sys.exit(report.exit_code)


@main.command(epilog=EPILOG_EXTRACT)
@click.argument("path", type=click.Path(dir_okay=False, allow_dash=True))
@click.option(
    "-o", "--output", type=click.Path(dir_okay=False, writable=True),
    help="Write the jump document here (.json or .npz; default JSON to stdout).",
)
@_extraction_options
def extract(path, output, **fits):
    """Estimate one-sided limits, with uncertainties, from the field document PATH.

    The result is a jump-state document whose sides carry an 'uncertainty'
    block, with the settings, the frames used and skipped and the track
    recorded under 'extraction'.
    """
    from .api import extract_path
    from .writers import tree_to_json, write_tree

    try:
        tree = extract_path(path, _settings(**fits))
    except JumpcheckError as err:
        click.echo(f"jumpcheck: {err}", err=True)
        sys.exit(EXIT_INPUT)
    frames = tree["extraction"]["frames"]
    if output:
        write_tree(tree, output)
        click.echo(
            f"{output}: {frames['used']} samples from {frames['total']} frames "
            f"({frames['skipped']} of {frames['selected']} selected skipped)",
            err=True,
        )
    else:
        click.echo(tree_to_json(tree).decode(), nl=False)


@main.command()
@click.argument("body", required=False)
def equations(body):
    """Print the jump conditions of BODY (string, sheet, elastica; default all) with check ids."""
    from .bodies import BODIES

    if body is not None and body not in BODIES:
        raise click.BadParameter(f"unknown body {body!r} (one of {', '.join(BODIES)})")
    for cls in [BODIES[body]] if body else BODIES.values():
        click.echo(f"{cls.name} — seed section \"{cls.section}\"")
        width = max(len(c.id) for c in cls.checks)
        for c in cls.checks:
            label = f"[{c.equation}]" if c.equation else ""
            click.echo(f"  {c.id:<{width}}  {c.formula}  {label}")
        click.echo("")


@main.command()
@click.argument("name", required=False)
@click.option(
    "-o", "--output", type=click.Path(writable=True), help="File (.json or .npz), or a folder with --all."
)
@click.option("--list", "list_", is_flag=True, help="List the built-in samples.")
@click.option("--all", "all_", is_flag=True, help="Write every sample into the folder given by -o.")
def sample(name, output, list_, all_):
    """Write the built-in exact solution NAME (JSON to stdout without -o).

    \b
    Examples:
      jumpcheck sample --list
      jumpcheck sample string-cayley -o cayley.json
      jumpcheck sample --all -o samples/
    """
    from .exact import SAMPLES
    from .writers import tree_to_json, write_tree

    if list_:
        width = max(map(len, SAMPLES))
        for s in SAMPLES.values():
            click.echo(f"{s.name:<{width}}  {s.description}")
        return
    if all_:
        if not output:
            raise click.UsageError("--all needs -o FOLDER")
        os.makedirs(output, exist_ok=True)
        for s in SAMPLES.values():
            write_tree(s.build(), os.path.join(output, s.filename))
        return
    if name is None:
        raise click.UsageError("give a sample NAME (see --list)")
    if name not in SAMPLES:
        raise click.BadParameter(f"unknown sample {name!r} (see jumpcheck sample --list)")
    tree = SAMPLES[name].build()
    if output:
        write_tree(tree, output)
    else:
        click.echo(tree_to_json(tree).decode(), nl=False)


@main.command()
@click.option("-o", "--output", type=click.Path(dir_okay=False, writable=True), help="Write the schema here.")
def schema(output):
    """Print the JSON Schema of jump-state documents."""
    from .schema import schema_json

    text = schema_json()
    if output:
        from .writers import atomic_write

        atomic_write(output, text.encode())
    else:
        click.echo(text, nl=False)


def run() -> None:
    """Console entry point: any JumpcheckError that escapes is one line and exit 2."""
    try:
        main(standalone_mode=True)
    except JumpcheckError as err:
        click.echo(f"jumpcheck: {err}", err=True)
        sys.exit(EXIT_INPUT)
