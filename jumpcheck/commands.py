"""What the commands do, given plain request objects (the click layer only fills these in).

Each ``execute_*`` writes to the streams it is given and returns the exit code
(docs/reference/spec.md §8); bad input is one line on the error stream and exit 2.
Configuration is read here: the library itself never reads it.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import IO, TYPE_CHECKING, Any, BinaryIO, TextIO, cast

from .config import Config, Names, load, refuse_loosening, search
from .errors import JumpcheckError, internal_errors
from .report import EXIT_FAIL, EXIT_INCONCLUSIVE, EXIT_INPUT, EXIT_OK, InputError

if TYPE_CHECKING:
    from .bodies import Body
    from .containers import Container
    from .containers._layout import RoleMap
    from .documents import Loader
    from .engine import Options
    from .lagrangian.body import ModelBody
    from .render import PartsRenderer, Renderer, RenderOptions
    from .report import RenderedReport, Report


@dataclass(frozen=True)
class CheckRequest:
    """What decides the checks; ``None`` or empty leaves a setting to the configuration."""

    rtol: float | None = None
    atol: float | None = None
    expect: Mapping[str, list[float]] = field(default_factory=dict)
    skip: tuple[str, ...] = ()
    only: tuple[str, ...] = ()
    boosts: tuple[tuple[float, float, float], ...] = ()
    #: who applies -P (a name or a velocity), over the file's jump.agent
    agent: Any = None
    #: True: the discontinuity is passive (over the file's jump.passive)
    passive: bool | None = None
    #: "sampled" or "all" (None: the configuration's, else sampled)
    invariance: str | None = None
    #: documents may not loosen tolerances or bring uncertainties (None: the configuration's)
    strict: bool | None = None
    #: "sample" or "record": what declared supplies are compared over (None: the configuration's)
    over: str | None = None
    #: an explicit configuration file; otherwise one is looked for (unless no_config)
    config: str | None = None
    no_config: bool = False
    #: fit settings for field documents (jumpcheck.extraction.Settings; None: the defaults)
    extraction: Any = None
    #: a model (a built-in model's name or a model file's path) for documents with body "model"
    model: str | None = None
    #: roles to names for files in other layouts (--map), over the file's own and the configuration's
    mapping: Mapping[str, Any] = field(default_factory=dict)

    def strict_in(self, config: Config) -> bool:
        return bool(self.strict if self.strict is not None else config.strict)


def use_model(spec: str) -> type[ModelBody]:
    """Load a model named on the command line or in the configuration (a built-in model's name or
    a model file's path: trusted code, imported) and register its body, so that its check ids
    and supplies are known; JumpcheckError (one line) if it cannot be loaded."""
    from .lagrangian import require_sympy

    require_sympy()
    from .lagrangian.body import model_body

    return model_body(spec)


def roles(mapping: Mapping[str, Any], config: Config) -> RoleMap | None:
    """The command line's mapping over the configuration's (None when neither maps anything)."""
    from .containers._layout import RoleMap

    return RoleMap.of(mapping, config.mapping) if (mapping or config.mapping) else None


def loader(request: CheckRequest, config: Config) -> Loader:
    """How documents are loaded: within the configuration's limits, strictly if asked, field
    documents extracted with the request's settings, files in other layouts read through the
    request's mapping over the configuration's; model documents may name the models of the
    command line (loaded here) and the configuration (loaded when a document needs one)."""
    from .documents import Loader

    models = tuple(dict.fromkeys(m for m in (request.model, config.model) if m))
    if request.model:  # the command line's at once; the configuration's when a document needs it
        use_model(request.model)
    return Loader(
        request.extraction, config.limits, request.strict_in(config), models, roles(request.mapping, config)
    )


@dataclass(frozen=True)
class ValidateRequest:
    paths: tuple[str, ...]
    checks: CheckRequest = field(default_factory=CheckRequest)
    #: None: the configuration's format, else text
    format: str | None = None
    output: str | None = None
    per_sample: bool = False
    jobs: int = 1
    #: a Dask scheduler's address: one task per file on that cluster (None: the configuration's)
    scheduler: str | None = None
    quiet: bool = False
    color: str = "auto"
    #: what an inconclusive verdict makes of the exit code: None (3), pass, fail or warn
    inconclusive: str | None = None


@dataclass(frozen=True)
class PlotRequest:
    paths: tuple[str, ...]
    output: str
    checks: CheckRequest = field(default_factory=CheckRequest)
    #: a frame of a field document (an index into its record): the figure of that frame's extraction
    frame: int | None = None
    #: the summary figure even of one file (several paths, a directory or a pattern always give it)
    summary: bool = False
    #: worker processes for a summary (0: one per CPU)
    jobs: int = 1


def _formats() -> tuple[str, ...]:
    from .render import RENDERERS

    return tuple(RENDERERS)


def names() -> Names:
    """What a configuration may name: every body's check ids and supplies, every format."""
    from .api import declarable_supplies, known_check_ids

    return Names(checks=known_check_ids, formats=_formats, supplies=declarable_supplies, model=use_model)


def configuration(request: CheckRequest, stderr: TextIO | None = None) -> Config:
    """The configuration that applies: ``--config FILE``, the discovered one (if trusted: an
    untrusted one is a warning on ``stderr``), or none. Under ``--strict`` (the request's or the
    configuration's), a configuration that loosens a verdict is a JumpcheckError."""
    if request.no_config:
        return Config()
    if request.config is not None:
        config = load(request.config, names())
    else:
        path, why = search()
        if why is not None and stderr is not None:
            stderr.write(f"jumpcheck: warning: {why}\n")
        config = load(path, names()) if path is not None else Config()
    if request.strict_in(config):
        refuse_loosening(config)
    return config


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
        agent=request.agent,
        passive=request.passive,
        invariance=request.invariance or config.invariance or "sampled",
        config_agent=config.agent,
        config_passive=config.passive,
        strict=request.strict_in(config),
        over=request.over or config.over,
    )


def _isatty(stream: IO[Any]) -> bool:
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
    from .batch import check_batch, expand, render_batch
    from .render.progress import ProgressBar
    from .writers import refuse_inputs

    try:
        checks = request.checks
        expansion = expand(request.paths)  # once: the batch checks what was refused here
        refuse_inputs(request.output, [*expansion.paths, checks.model, checks.config])
        config = configuration(request.checks, stderr)
        fmt = request.format or config.format or "text"
        renderer = render.get(fmt)
        per_sample = request.per_sample or renderer.needs_per_sample
        documents = loader(request.checks, config)  # first: the models' check ids become known
        opts = options(request.checks, config, per_sample=per_sample)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    scheduler = request.scheduler or config.scheduler
    render_options = render.RenderOptions(
        per_sample=request.per_sample,
        color=use_color(request.color, stdout, to_file=request.output is not None, env=env),
        quiet=request.quiet,
    )
    # worker processes render their cases' parts of a report made of parts (-j N: far cheaper
    # to send back than the reports); the parent writes them as it would have rendered them
    parts = renderer.parts(render_options) if request.jobs != 1 and scheduler is None else None
    try:
        bar_color = use_color(request.color, stderr, to_file=False, env=env)
        with ProgressBar(stderr, enabled=not request.quiet and _isatty(stderr), color=bar_color) as bar:
            report: Report | RenderedReport
            if parts is not None:
                report = render_batch(
                    expansion, opts, documents, parts, jobs=request.jobs, progress=bar.update
                )
            else:
                report = check_batch(
                    expansion, opts, documents, jobs=request.jobs, progress=bar.update, client=scheduler
                )
    except JumpcheckError as err:  # the scheduler cannot be reached, or dask is not installed
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    report = dataclasses.replace(report, configuration=config.source)
    _print_errors(report.errors, stderr)
    if report.checked_nothing:
        stderr.write(
            "jumpcheck: nothing was checked: every check was skipped (--skip, --only, the "
            "configuration) or does not apply\n"
        )
    code = _with_inconclusive(report.exit_code, request.inconclusive or config.inconclusive, stderr)
    if request.output is None:
        _write_report(renderer, report, stdout, render_options)
        return code
    from .writers import atomic_open

    try:
        with atomic_open(request.output) as handle:
            _write_report(renderer, report, cast(TextIO, handle), render_options)  # opened as text
    except OSError as err:
        stderr.write(f"{request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    return code


def _write_report(
    renderer: Renderer, report: Report | RenderedReport, stream: TextIO, options: RenderOptions
) -> None:
    """The report of the run (a RenderedReport only when ``renderer.parts()`` made its parts)."""
    from .report import Report

    if isinstance(report, Report):
        renderer.write(report, stream, options)
    else:
        cast("PartsRenderer", renderer).write(report, stream, options)


def _with_inconclusive(code: int, mode: str | None, stderr: TextIO) -> int:
    """The exit code with inconclusive verdicts counted as ``mode`` says (exit 3 when None)."""
    if code != EXIT_INCONCLUSIVE or mode is None:
        return code
    if mode == "warn":
        stderr.write("jumpcheck: warning: some checks were inconclusive (see the report)\n")
    return EXIT_FAIL if mode == "fail" else EXIT_OK


def _refused(output: str | None, inputs: list[str | None], stderr: TextIO) -> bool:
    """Whether ``output`` is one of ``inputs`` (see :func:`jumpcheck.writers.refuse_inputs`),
    said in one line."""
    from .writers import refuse_inputs

    try:
        refuse_inputs(output, inputs)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return True
    return False


def execute_plot(request: PlotRequest, stderr: TextIO) -> int:
    """Draw a figure into ``request.output``: a document's supplies and residuals (checked with
    per-sample values), one frame of a field document's extraction (``frame``), or the summary
    of several files (``summary``, several paths, a directory or a pattern).

    Exit 0 once the figure is written, whatever the checks say (``validate`` gives verdicts);
    2 for bad input, a bad figure name or no matplotlib (a summary is still written when some
    of its files are unreadable: they are listed in it, and the exit code is 2).
    """
    from .batch import expand
    from .render import plot

    checks = request.checks
    if _refused(request.output, [*expand(request.paths).paths, checks.model, checks.config], stderr):
        return EXIT_INPUT
    try:
        kind = plot.figure_format(request.output)
        plot.require()  # before any work: without matplotlib, say so at once
        mode = _plot_mode(request)
        config = configuration(request.checks, stderr)
        documents = loader(request.checks, config)
        opts = options(request.checks, config, per_sample=mode == "case")
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    if mode == "summary":
        from .batch import check_batch

        report = check_batch(request.paths, opts, documents, jobs=request.jobs)
        _print_errors(report.errors, stderr)
        drawn = _drawn(lambda: plot.summary_figure(report), kind, request.output, stderr)
        code = EXIT_INPUT if drawn is None else _write(request.output, drawn, stderr)
        return EXIT_INPUT if report.errors else code
    path = request.paths[0]
    try:
        with internal_errors(path):
            if mode == "frame":
                draw, messages = _frame(path, request, documents)
            else:
                draw, messages = _case(path, opts, documents)
    except JumpcheckError as err:
        stderr.write(f"{path}: {err.with_source(path).located()}\n")
        return EXIT_INPUT
    for message in messages:
        stderr.write(f"{path}: extraction: {message}\n")
    data = _drawn(draw, kind, request.output, stderr)
    return EXIT_INPUT if data is None else _write(request.output, data, stderr)


def _plot_mode(request: PlotRequest) -> str:
    """ "frame", "summary" or "case"; JumpcheckError when --frame is given with a batch."""
    from .batch import expand

    batch = request.summary or len(request.paths) != 1 or expand(request.paths).items != list(request.paths)
    if request.frame is None:
        return "summary" if batch else "case"
    if batch:
        raise JumpcheckError(
            "draws one frame of one field document: give one file, without --summary", field="--frame"
        )
    return "frame"


def _case(path: str, opts: Options, documents: Loader) -> tuple[Any, list[str]]:
    """How to draw a document's figure, and its extraction's diagnostics."""
    from .engine import check_document
    from .render import plot

    doc, source = documents(path)
    case = check_document(doc, source, opts)
    context = plot.context(doc, opts, case.agent)
    messages = ((case.extraction or {}).get("diagnostics") or {}).get("messages") or []
    return (lambda: plot.figure(case, context)), list(messages)


def _frame(path: str, request: PlotRequest, documents: Loader) -> tuple[Any, list[str]]:
    """How to draw a field document's frame, and its extraction's diagnostics."""
    from .documents import validated
    from .extraction import diagnose
    from .formats.fields import is_fields
    from .render import plot

    doc, source = validated(path, documents.limits, documents.models, documents.roles)
    if not is_fields(doc):
        raise JumpcheckError(
            f"a frame is drawn from a field document (kind 'fields'), this is kind {doc.kind!r}: "
            "plot it without --frame",
            field="--frame",
        )
    if doc.body in ("sheet", "sheet-tip"):  # a frame is drawn along a string's or elastica's s
        raise JumpcheckError(
            f"a frame is drawn from the nodes of a string or an elastica, not of a {doc.body}: "
            "plot it without --frame (its extracted supplies and checks)",
            field="--frame",
        )
    try:
        diagnosis = diagnose(doc, request.checks.extraction, request.frame)
    except JumpcheckError as err:
        if err.field == "frame":
            err.field = "--frame"
        raise
    from .units import table

    name = getattr(doc, "name", None)
    units = table(getattr(doc, "units", None), doc.body)
    draw = lambda: plot.frame_figure(diagnosis, name=name, source=source, units=units)  # noqa: E731
    return draw, diagnosis["messages"]


def _drawn(draw: Callable[[], Any], kind: str, output: str, stderr: TextIO) -> bytes | None:
    """The bytes of the figure ``draw()`` makes, or None after one line on ``stderr``."""
    from .render import plot

    try:
        with internal_errors(output):
            return plot.image(draw(), kind)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return None


def _write(path: str, data: bytes, stderr: TextIO) -> int:
    """Write ``data`` to ``path`` atomically; a failure is one line and exit 2."""
    from .writers import atomic_write

    try:
        atomic_write(path, data)
    except OSError as err:
        stderr.write(f"{path}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    return EXIT_OK


@dataclass(frozen=True)
class ExtractRequest:
    path: str
    #: jumpcheck.extraction.Settings (None: the defaults)
    settings: Any = None
    #: None or "-": standard output; else a file whose suffix names its container
    output: str | None = None
    #: roles to names for files in other layouts (--map)
    mapping: Mapping[str, Any] = field(default_factory=dict)
    #: an explicit configuration file (its ``map``); otherwise one is looked for (unless no_config)
    config: str | None = None
    no_config: bool = False
    #: the container to write (a name of jumpcheck.containers.CONTAINERS); None: the output's
    #: suffix, JSON on standard output
    format: str | None = None
    #: a model (a built-in model's name or a model file's path) for documents with body "model"
    model: str | None = None


def _extract_container(request: ExtractRequest) -> Container:
    """The container the extraction is written in: --format, else the output's suffix, else JSON."""
    from .containers import CONTAINERS, by_suffix

    to_stdout = request.output in (None, "-")
    named = by_suffix(request.output) if request.output is not None and not to_stdout else None
    if request.format is not None:
        container = CONTAINERS.get(request.format) or by_suffix(f"x.{request.format}")  # nc, h5
        if container is None:
            from .quantities import suggest

            raise JumpcheckError(
                f"unknown format {request.format!r}{suggest(request.format, CONTAINERS)} "
                f"(one of {', '.join(CONTAINERS)})",
                field="--format",
            )
        if named is not None and named.name != container.name:
            suffix = f"the suffix of {request.output} says {named.name}"
            raise JumpcheckError(f"--format {container.name}, but {suffix}")
    else:
        container = named or CONTAINERS["json"]
    if to_stdout and container.directory:
        raise JumpcheckError(
            f"a {container.name} store is a directory and cannot go to standard output: "
            f"give -o NAME{container.suffixes[0]}",
            field="--format",
        )
    return container


def execute_extract(
    request: ExtractRequest, stdout: TextIO, stderr: TextIO, stdout_bytes: BinaryIO | None = None
) -> int:
    """Extract a field document's one-sided limits into a jump-state document, written to a file
    or to standard output (JSON text, or another container's bytes with ``format``)."""
    from .documents import extracted_tree, validated
    from .writers import write_tree

    to_stdout = request.output in (None, "-")
    binary = stdout_bytes if stdout_bytes is not None else getattr(stdout, "buffer", None)
    if _refused(request.output, [request.path, request.model, request.config], stderr):
        return EXIT_INPUT
    try:
        container = _extract_container(request)
        if to_stdout and container.name != "json":
            if binary is None:
                raise JumpcheckError(f"standard output takes text here: {container.name} needs -o FILE")
            if _isatty(binary):
                raise JumpcheckError(f"{container.name} is binary: redirect standard output, or give -o FILE")
        config = configuration(CheckRequest(config=request.config, no_config=request.no_config), stderr)
        models = tuple(dict.fromkeys(m for m in (request.model, config.model) if m))
        if request.model:  # the configuration's when the document needs one
            use_model(request.model)
        document, source = validated(request.path, config.limits, models, roles(request.mapping, config))
        tree = extracted_tree(document, source, request.settings)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    frames = tree["extraction"]["frames"]
    if to_stdout:
        try:
            data = container.implementation("-").dumps(tree)
        except JumpcheckError as err:
            stderr.write(f"{err}\n")
            return EXIT_INPUT
        if container.name == "json":
            stdout.write(data.decode())
        else:
            stdout.flush()
            assert binary is not None, "checked above: a binary container needs a binary stdout"
            binary.write(data)
            binary.flush()
        return EXIT_OK
    assert request.output is not None, "not standard output: a file"
    try:
        write_tree(tree, request.output, container)
    except JumpcheckError as err:
        stderr.write(f"{err.with_source(request.output)}\n")
        return EXIT_INPUT
    except OSError as err:
        stderr.write(f"{request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    stderr.write(
        # (a sheet's line gives several samples per frame, one per point)
        f"{request.output}: {frames.get('samples', frames['used'])} samples from {frames['total']} frames "
        f"({frames['skipped']} of {frames['selected']} selected skipped)\n"
    )
    return EXIT_OK


def execute_equations(
    body: str | None,
    stdout: TextIO,
    stderr: TextIO,
    *,
    model: str | None = None,
    latex: bool = False,
) -> int:
    """Print the jump conditions of ``body`` (every body when None) with their check ids; with
    ``model``, the conditions derived from that model (text, or a LaTeX ``align`` block)."""
    from .bodies import BODIES, is_model
    from .quantities import suggest

    if model is not None:
        return _model_equations(body, model, latex, stdout, stderr)
    if latex:
        stderr.write("--latex prints a model's derived conditions: give --model PATH|NAME\n")
        return EXIT_INPUT
    if body is not None and body not in BODIES:
        stderr.write(f"unknown body {body!r}{suggest(body, BODIES)} (one of {', '.join(BODIES)})\n")
        return EXIT_INPUT
    for cls in [BODIES[body]] if body else [b for name, b in BODIES.items() if not is_model(name)]:
        stdout.write(f'{cls.name} — seed section "{cls.section}"\n')
        width = max(len(c.id) for c in cls.checks)
        for c in cls.checks:
            label = f"[{c.equation}]" if c.equation else ""
            stdout.write(f"  {c.id:<{width}}  {c.formula}  {label}".rstrip() + "\n")
        _supply_words(cls, stdout, "  ")
        stdout.write("\n")
    return EXIT_OK


def _supply_words(cls: type[Body], stdout: TextIO, indent: str) -> None:
    stdout.write(
        f"{indent}supplies (P and E are the paper's brackets: F_ext = -P is the external force,\n"
        f"{indent}E > 0 is power taken out of the body at the discontinuity):\n"
    )
    width = max(len(s.name) for s in cls.supplies)
    for supply in cls.supplies:
        stdout.write(f"{indent}{supply.name:<{width}}  {supply.doc}\n")


def _model_equations(body: str | None, model: str, latex: bool, stdout: TextIO, stderr: TextIO) -> int:
    if body is not None:
        stderr.write(f"give a body ({body!r}) or --model, not both\n")
        return EXIT_INPUT
    try:
        cls = use_model(model)
        from .lagrangian.render import equations_latex, equations_text

        text = equations_latex(cls.derivation) if latex else equations_text(cls.derivation)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    stdout.write(text)
    if not latex:
        stdout.write("\n")
        _supply_words(cls, stdout, "")
    return EXIT_OK


@dataclass(frozen=True)
class SampleRequest:
    name: str | None = None
    output: str | None = None
    list: bool = False
    all: bool = False


def execute_sample(request: SampleRequest, stdout: TextIO, stderr: TextIO) -> int:
    """List the built-in exact solutions, or write one (JSON to stdout without an output) or all."""
    from .containers import CONTAINERS
    from .exact import SAMPLES
    from .quantities import suggest
    from .writers import write_tree

    if request.list:
        width = max(map(len, SAMPLES))
        for s in SAMPLES.values():
            stdout.write(f"{s.name:<{width}}  {s.description}\n")
        return EXIT_OK
    try:
        if request.all:
            if not request.output:
                raise JumpcheckError("--all needs -o FOLDER")
            os.makedirs(request.output, exist_ok=True)
            for s in SAMPLES.values():
                write_tree(s.build(), os.path.join(request.output, s.filename))
            return EXIT_OK
        if request.name is None:
            raise JumpcheckError("give a sample NAME (see --list)")
        if request.name not in SAMPLES:
            hint = suggest(request.name, SAMPLES)
            raise JumpcheckError(f"unknown sample {request.name!r}{hint} (see jumpcheck sample --list)")
        tree = SAMPLES[request.name].build()
        if request.output:
            write_tree(tree, request.output)
        else:
            stdout.write(CONTAINERS["json"].implementation().dumps(tree).decode())
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    except OSError as err:
        stderr.write(f"{err.filename or request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    return EXIT_OK


def execute_schema(
    kind: str, output: str | None, stdout: TextIO, stderr: TextIO, *, model: str | None = None
) -> int:
    """Print (or write) the JSON Schema of jump-state or field documents (of one model's, with
    ``model``)."""
    from .schema import schema_json

    if _refused(output, [model], stderr):
        return EXIT_INPUT
    try:
        text = schema_json(kind, use_model(model) if model is not None else None)
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    if output is None:
        stdout.write(text)
        return EXIT_OK
    return _write(output, text.encode(), stderr)


@dataclass(frozen=True)
class RecordRequest:
    """``jumpcheck record mujoco MODEL STATES --bodies B``: a saved rollout as a field document."""

    model: str
    states: str
    #: a glob over body names, or body names separated by commas (root first)
    bodies: str
    end: str | None = None
    #: None: JSON to standard output; else a file whose suffix names its container
    output: str | None = None


def execute_record_mujoco(request: RecordRequest, stdout: TextIO, stderr: TextIO) -> int:
    """Replay a MuJoCo rollout through its model and write the field document (docs/reference/spec.md
    §6.2)."""
    from .containers import CONTAINERS
    from .writers import write_tree

    try:
        from .adapters.mujoco import replay
    except ImportError as err:
        stderr.write(f"jumpcheck: {err}\n")
        return EXIT_INPUT
    if _refused(request.output, [request.model, request.states], stderr):
        return EXIT_INPUT
    bodies = request.bodies
    chain: str | list[str] = [b.strip() for b in bodies.split(",")] if "," in bodies else bodies
    try:
        tree = replay(request.model, request.states, chain, end=request.end)
    except JumpcheckError as err:
        stderr.write(f"jumpcheck: {err}\n")
        return EXIT_INPUT
    if request.output is None:
        stdout.write(CONTAINERS["json"].implementation().dumps(tree).decode())
        return EXIT_OK
    try:
        write_tree(tree, request.output)
    except OSError as err:
        stderr.write(f"{request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    f = tree["fields"]
    stderr.write(
        f"{request.output}: {f['t'].size} frames of {f['s'].size} nodes ({f['s_sigma'].size} links, "
        f"mu = {tree['params']['mu']:.6g}) from {request.states}\n"
    )
    return EXIT_OK


@dataclass(frozen=True)
class ConvergeRequest:
    """``jumpcheck converge``: runs of one problem at several resolutions."""

    paths: tuple[str, ...]
    #: node spacings, or node counts, one per run (None: each field document's fields.s)
    h: tuple[float, ...] | None = None
    nodes: tuple[int, ...] | None = None
    #: the formal order (assumed with two runs; with three or more, judges the asymptotic range)
    order: float | None = None
    expect: Mapping[str, Any] = field(default_factory=dict)
    rtol: float | None = None
    atol: float | None = None
    coverage: float = 3.0
    agent: Any = None
    #: fit settings for field documents (jumpcheck.extraction.Settings; None: the defaults)
    extraction: Any = None
    model: str | None = None
    mapping: Mapping[str, Any] = field(default_factory=dict)
    format: str = "text"
    output: str | None = None
    color: str = "auto"
    #: what an inconclusive verdict makes of the exit code: None (3), pass, fail or warn
    inconclusive: str | None = None


def execute_converge(
    request: ConvergeRequest, stdout: TextIO, stderr: TextIO, env: Mapping[str, str] = os.environ
) -> int:
    """Read every run (each unreadable one is a line on ``stderr``, and exit 2), analyse the
    series and write its report; the exit code of its verdicts (docs/reference/spec.md §8)."""
    from .containers._layout import RoleMap
    from .documents import validated
    from .limits import DEFAULT
    from .render import converge as render
    from .resolution import converge_documents

    models = (request.model,) if request.model else ()
    try:
        for spec in models:
            use_model(spec)
        roles_ = RoleMap.of(request.mapping) if request.mapping else None
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    documents, failed = [], False
    for path in request.paths:
        try:
            with internal_errors(path):
                documents.append(validated(path, DEFAULT, models, roles_))
        except JumpcheckError as err:
            stderr.write(f"{err.with_source(path)}\n")
            failed = True
    if failed:
        return EXIT_INPUT
    try:
        with internal_errors():
            report = converge_documents(
                documents,
                h=request.h,
                nodes=request.nodes,
                order=request.order,
                expect=request.expect,
                rtol=request.rtol,
                atol=request.atol,
                coverage=request.coverage,
                agent=request.agent,
                extraction=request.extraction,
                models=models,
            )
    except JumpcheckError as err:
        stderr.write(f"{err}\n")
        return EXIT_INPUT
    color = use_color(request.color, stdout, to_file=request.output is not None, env=env)
    code = _with_inconclusive(report.exit_code, request.inconclusive, stderr)
    if request.output is None:
        render.write_format(report, request.format, stdout, color)
        return code
    from .writers import atomic_open

    try:
        with atomic_open(request.output) as handle:
            render.write_format(report, request.format, cast(TextIO, handle), False)  # opened as text
    except OSError as err:
        stderr.write(f"{request.output}: cannot write: {err.strerror or err}\n")
        return EXIT_INPUT
    return code


__all__ = [
    "CheckRequest",
    "ConvergeRequest",
    "ExtractRequest",
    "PlotRequest",
    "RecordRequest",
    "SampleRequest",
    "ValidateRequest",
    "configuration",
    "execute_converge",
    "execute_equations",
    "execute_extract",
    "execute_plot",
    "execute_record_mujoco",
    "execute_sample",
    "execute_schema",
    "execute_validate",
    "loader",
    "names",
    "options",
    "roles",
    "use_color",
    "use_model",
]
