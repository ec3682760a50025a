"""A sheet's line discontinuity from fields: one-sided space-time fits on each side of the line.

The fields are given at scattered material nodes ``fields.lam`` (n × 2; a grid flattened is a
special case) in every frame; the line is given as a track of L points per frame,
``track.lam0`` (m × L × 2), ordered along the line. Point ``p`` of every frame is the same
curve coordinate ``l_p`` (``track.l``, default 0, 1, …): the paper's ``λ0^α(l, t)``, with ``l``
independent of time (section "A line discontinuity in a sheet"), so that ``lam0_dot`` is
``∂tλ0^α`` at fixed l, ``lam0_ddot`` its time derivative and ``lam0_l`` the derivative along l.

At each line point and frame, on each side, one least-squares polynomial in
``(λ - λ0, t - t_j)`` over the nodes within the window radius of the line point and the frames
of the time window gives every limit at once: ``X``, ``X_a``, ``X_ab`` and, from the terms in t,
``X_t``, ``X_ta``, ``X_tt`` (from ``fields.X_t``' own fit when it is given), the stress and the
density. A node at frame ``j'`` belongs to the side that its signed distance to the line at
``j'`` (along the line's material normal, the side ``ν^α`` points into being plus) says, so the
line may sweep nodes during the time window. Its uncertainty is, in quadrature, the fit's
standard error (from its residuals), the change of the limit when the window radius grows to
``outer``, and its change to the next degree (truncation). The ``uncertainty`` blocks have the
layout of the string extraction's, so that the verdicts on measured data
(docs/reference/spec.md §9) apply.

>>> from jumpcheck.extraction.sheet import sheet_from_fields      # doctest: +SKIP
>>> result = sheet_from_fields(tree, {"radius": 0.2})             # doctest: +SKIP
>>> result.tree["plus"]["uncertainty"]["X_a"]                     # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._types import Document
from ..errors import JumpcheckError
from ..formats._base import TOLERANCE, UNITS_DOC
from ..formats._spec import Block, Field, as_tree, grid, validate
from ..formats.sheet import DOCUMENT as SHEET
from ..formats.sheet import PARAMS
from ..tolerances import SYMMETRY_RTOL
from ._fit import fit

FIELDS = Block(
    "SheetFields",
    "A sheet's fields at n material nodes (scattered, or a grid flattened) in m frames.",
    {
        "lam": grid(2, "material coordinates λ^a of the n nodes, n × 2", required=True),
        "t": grid(1, "time of the m frames", required=True, increasing=True),
        "X": grid(3, "node positions, m × n × d (d = 2 or 3; planar: z = 0)", required=True),
        "X_t": grid(3, "node (material) velocities, m × n × d (default: from the time fits)"),
        "sigma": grid(4, "surface stress sigma^ab at the nodes, m × n × 2 × 2", required=True),
        "mu": grid(2, "mass per area at the nodes, m × n (default params.mu)"),
    },
)

TRACK = Block(
    "SheetTrack",
    "The line λ0(l, t): L points per frame, ordered along the line, point p always at l_p.",
    {
        "lam0": grid(
            3, "material coordinates of the line's L points in each frame, m × L × 2", required=True
        ),
        "l": grid(1, "curve coordinate l of the L points (default 0, 1, …)", increasing=True),
    },
)

#: the extraction's settings: name -> (default, what it is)
SETTINGS: dict[str, tuple[Any, str]] = {
    "radius": (
        None,
        "window radius in material coordinates (default: window × the node spacing, else per "
        "point the least radius that holds 8 nodes per spatial term on each side: auto_radius)",
    ),
    "window": (None, "window radius in node spacings, when radius is not given"),
    "outer": (None, "the second window radius, for the spread (default 2 × radius)"),
    "gap": (0.0, "nodes closer to the line than this many node spacings are left out"),
    "degree": (2, "total degree of the polynomial in (λ, t) (>= 2)"),
    "time_degree": (2, "largest power of t in it (>= 2)"),
    "time_window": (5, "frames in each time window (odd; shifted at the record's ends)"),
    "frames": (None, "which frames to extract (START:STOP[:STEP]; default all)"),
}


@dataclass(frozen=True)
class SheetExtraction:
    """The sheet jump tree (a sample per line point and frame, frame-major) and its record."""

    tree: dict[str, Any]
    info: dict[str, Any]
    #: indices of the frames that became samples (each gives L samples)
    frames: np.ndarray = dataclasses.field(repr=False)


def _check(doc: Document) -> None:
    """Shapes against ``t``, ``lam`` and the track; the stress's symmetry; a density."""
    f = doc.fields
    m, n = f.t.shape[0], f.lam.shape[0]
    object.__setattr__(doc, "n_samples", m)
    if f.lam.shape[1] != 2:
        raise JumpcheckError(
            f"expected n × 2 node coordinates, got {f.lam.shape[1]} columns", field="fields.lam"
        )
    want = {"X": (m, n), "X_t": (m, n), "sigma": (m, n, 2, 2), "mu": (m, n)}
    for name, shape in want.items():
        value = getattr(f, name)
        if value is not None and value.shape[: len(shape)] != shape:
            have, expected = "×".join(map(str, value.shape)), "×".join(map(str, shape))
            raise JumpcheckError(
                f"has shape {have}, expected {expected}{'×d' * (len(shape) == 2 and name[0] == 'X')}",
                field=f"fields.{name}",
            )
    sigma = f.sigma
    size = np.abs(sigma).max(axis=(-2, -1))
    bad = ~(np.abs(sigma[..., 0, 1] - sigma[..., 1, 0]) <= SYMMETRY_RTOL * size)
    if bad.any():
        j, i = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise JumpcheckError(
            "not symmetric: sigma^12 differs from sigma^21", field="fields.sigma", index=(int(j), int(i))
        )
    if f.mu is not None and not (f.mu > 0).all():
        raise JumpcheckError("must be > 0", field="fields.mu")
    _check_rest(doc, m)


def _check_rest(doc: Document, m: int) -> None:
    """The track, the parameters and the declared supplies."""
    lam0 = doc.track.lam0
    if lam0.shape[0] != m:
        raise JumpcheckError(f"has {lam0.shape[0]} frames, but fields.t has {m}", field="track.lam0")
    if (lam0[..., 2:] != 0).any():  # (a grid of 3 axes reads as vectors: 2 components promoted with 0)
        raise JumpcheckError("expected m × L × 2 material coordinates, got 3 components", field="track.lam0")
    object.__setattr__(doc.track, "lam0", np.ascontiguousarray(lam0[..., :2]))
    L = lam0.shape[1]
    if L < 3:
        raise JumpcheckError(
            f"needs at least 3 points along the line (for ∂l λ0), got {L}", field="track.lam0"
        )
    if doc.track.l is not None and doc.track.l.shape[0] != L:
        raise JumpcheckError(
            f"has {doc.track.l.shape[0]} entries, but track.lam0 has {L} points", field="track.l"
        )
    if doc.params.mu is None and doc.fields.mu is None:
        raise JumpcheckError("required unless fields.mu is given", field="params.mu")
    if doc.params.a is not None and doc.params.a.shape[0] != 1:
        raise JumpcheckError("give one reference metric (1 × 2 × 2) in a field document", field="params.a")
    supplies = doc.supplies
    for name in SHEET.fields["supplies"].inner.fields:
        value = getattr(supplies, name, None) if supplies is not None else None
        if value is not None and value.shape[0] not in (1, m):
            raise JumpcheckError(
                f"has {value.shape[0]} samples: give 1, or one per frame ({m})", field=f"supplies.{name}"
            )


DOCUMENT = Block(
    "SheetFieldsDocument",
    "Fields of a sheet at material nodes × frames, with the track of its line discontinuity "
    "(docs/reference/spec.md §6.2).",
    {
        "jumpcheck": Field("literal", "format version", required=True, choices=(1,)),
        "kind": Field("literal", "document kind", required=True, choices=("fields",)),
        "body": Field("literal", "the body", required=True, choices=("sheet",)),
        "name": Field("str", "case name shown in reports"),
        "params": Field("block", "as in the sheet's jump document", required=True, block=PARAMS),
        "fields": Field("block", "the fields", required=True, block=FIELDS),
        "track": Field("block", "the line in each frame", required=True, block=TRACK),
        "supplies": Field(
            "block", "declared supplies, for the jump document", block=SHEET.fields["supplies"].inner
        ),
        "tolerance": Field("block", "tolerances, for the jump document", block=TOLERANCE),
        "units": Field("units", UNITS_DOC),
        "recorder": Field(
            "info", "what recorded the fields, informational; passed on to the extraction record"
        ),
    },
    _check,
)


@dataclass(frozen=True)
class _Config:
    """Concrete settings, lengths in material coordinates."""

    #: None until chosen from the data (:func:`auto_radius`)
    radius: float | None
    outer: float | None
    gap: float
    degree: int
    time_degree: int
    time_window: int
    frames: slice
    #: the node spacing (median distance to the nearest node)
    h: float
    #: the window radius and the outer one at each selected frame and line point (k, L)
    radius_at: np.ndarray | None = None
    outer_at: np.ndarray | None = None

    @property
    def radii(self) -> tuple[np.ndarray, np.ndarray]:
        """The window radius and the outer one at each selected frame and line point (k, L)."""
        assert self.radius_at is not None, "radii chosen by sheet_from_fields"
        assert self.outer_at is not None, "radii chosen by sheet_from_fields"
        return self.radius_at, self.outer_at

    def chosen(self, frames: np.ndarray, L: int, auto: Any) -> _Config:
        """These settings with their radii at ``frames`` (k) and L points: the given ones, else
        ``auto()`` (k, L); the outer radius twice the radius unless given."""
        k = frames.size
        radius = np.full((k, L), self.radius) if self.radius is not None else auto()
        if not (radius > 0).all():
            raise JumpcheckError(
                "the window radius is 0 at a line point: its nodes coincide", field="fields.lam"
            )
        outer = 2.0 * radius if self.outer is None else np.full((k, L), self.outer)
        if self.outer is not None and not (outer > radius).all():
            raise JumpcheckError(
                f"must exceed the radius ({float(radius.max()):g}), got {self.outer:g}", field="outer"
            )
        return dataclasses.replace(self, radius_at=radius, outer_at=outer)

    def describe(self) -> dict[str, Any]:
        start, stop, step = self.frames.start, self.frames.stop, self.frames.step
        text = f"{'' if start is None else start}:{'' if stop is None else stop}"
        return {
            "method": "one-sided least squares in (λ, t) on each side of the line",
            "radius": _size(self.radius, self.radii[0]),
            "outer": _size(
                self.outer if self.outer is not None or self.radius is None else 2 * self.radius,
                self.radii[1],
            ),
            # in node spacings, as the setting is given (gap is kept in material coordinates)
            "gap": float(f"{self.gap / self.h:.6g}") if self.h > 0 else 0.0,
            "degree": self.degree,
            "time_degree": self.time_degree,
            "time_window": self.time_window,
            "frames": "all"
            if text == ":" and step is None
            else text + (f":{step}" if step is not None else ""),
        }


def _size(given: float | None, at: np.ndarray) -> float | str:
    """A radius as the settings show it: the given number, or the range chosen per point."""
    if given is not None:
        return float(f"{given:.6g}")
    return f"{float(at.min()):.4g} to {float(at.max()):.4g} (per point)"


def _given(value: Any) -> dict[str, Any]:
    """The settings given: a dict, the string extraction's Settings (its windows and gaps in
    node spacings) or None."""
    if value is None:
        return {}
    if isinstance(value, Mapping):
        unknown = [k for k in value if k not in SETTINGS]
        if unknown:
            from ..quantities import suggest

            raise JumpcheckError(
                f"unknown setting of a sheet's extraction{suggest(str(unknown[0]), tuple(SETTINGS))}",
                field=str(unknown[0]),
            )
        return {k: v for k, v in value.items() if v is not None}
    from ._extract import Settings

    if not isinstance(value, Settings):
        raise JumpcheckError(
            f"expected Settings or a dict of them, got {type(value).__name__}", field="settings"
        )
    if value.block is not None:
        raise JumpcheckError(
            "a sheet's extraction has no blocks of frames (no adaptive choice)", field="block"
        )
    keys = ("degree", "window", "gap", "time_degree", "time_window", "frames")
    return {k: getattr(value, k) for k in keys if getattr(value, k) is not None}


def _integer(value: Any, name: str, least: int) -> int:
    # (a bool is an Integral: refused; typeshed does not register bool so, hence the ignore)
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) or int(value) < least:  # type: ignore[redundant-expr, unreachable]
        raise JumpcheckError(f"must be an integer >= {least}, got {value!r}", field=name)
    return int(value)


def _length(value: Any, name: str, positive: bool = True) -> float:
    bool_ = isinstance(value, (bool, np.bool_))  # a bool is a Real: refused
    ok = isinstance(value, numbers.Real) and not bool_ and bool(np.isfinite(float(value)))
    if not ok or float(value) < 0 or (positive and float(value) == 0):
        raise JumpcheckError(f"must be a number {'>' if positive else '>='} 0, got {value!r}", field=name)
    return float(value)


def configure(doc: Document, settings: Any = None) -> _Config:
    """The concrete settings of ``doc``'s extraction (:data:`SETTINGS`); a bad one raises
    JumpcheckError naming it."""
    given = {k: v for k, (v, _) in SETTINGS.items()} | _given(settings)
    h = node_spacing(doc.fields.lam)
    degree = _integer(given["degree"], "degree", 2)
    time_degree = _integer(given["time_degree"], "time_degree", 2)
    window = _integer(given["time_window"], "time_window", time_degree + 1)
    if window % 2 == 0:
        raise JumpcheckError(f"must be odd, got {window}", field="time_window")
    if window > doc.fields.t.shape[0]:
        raise JumpcheckError(
            f"needs {window} frames, the record has {doc.fields.t.shape[0]}", field="time_window"
        )
    radius, outer = None, None
    if given["radius"] is not None:
        radius = _length(given["radius"], "radius")
    elif given["window"] is not None:
        radius = _length(given["window"], "window") * h
    if given["outer"] is not None:
        outer = _length(given["outer"], "outer")
        if radius is not None and outer <= radius:
            raise JumpcheckError(f"must exceed the radius ({radius:g}), got {outer:g}", field="outer")
    frames = given["frames"]
    if isinstance(frames, str):
        from ._extract import parse_frames

        frames = parse_frames(frames)
    elif frames is None:
        frames = slice(None)
    elif not isinstance(frames, slice):
        raise JumpcheckError(f"expected START:STOP[:STEP] text or a slice, got {frames!r}", field="frames")
    gap = _length(given["gap"], "gap", positive=False) * h
    return _Config(radius, outer, gap, degree, time_degree, window, frames, h)


def node_spacing(lam: np.ndarray) -> float:
    """The median distance from a node to its nearest neighbour (over at most 512 nodes, evenly
    picked, against all of them), in material coordinates."""
    n = lam.shape[0]
    if n < 2:
        raise JumpcheckError(f"needs at least 2 nodes, got {n}", field="fields.lam")
    pick = np.unique(np.linspace(0, n - 1, min(n, 512)).astype(int))
    d = np.linalg.norm(lam[pick, None, :] - lam[None, :, :], axis=-1)
    d[np.arange(pick.size), pick] = np.inf
    nearest = d.min(axis=1)
    h = float(np.median(nearest))
    if not h > 0:
        raise JumpcheckError("nodes coincide (their median nearest distance is 0)", field="fields.lam")
    return h


#: nodes per spatial term of the fit in the default window (fewer where a side has fewer)
PER_TERM = 8
#: the least nodes per spatial term on each side of a line point
LEAST_PER_TERM = 2


def auto_radius(doc: Document, cfg: _Config, frames: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """At each selected frame and line point (k, L), the least radius that holds
    :data:`PER_TERM` nodes per spatial term of the fit (48 at degree 2) beyond the gap on each
    side, or all the nodes of a side that has fewer (at least :data:`LEAST_PER_TERM` per term)."""
    lam, lam0 = doc.fields.lam, doc.track.lam0
    terms = (cfg.degree + 1) * (cfg.degree + 2) // 2
    L, n = lam0.shape[1], lam.shape[0]
    size = max(1, CHUNK_ENTRIES // (L * n))
    radius = np.zeros((frames.size, L))
    for i in range(0, frames.size, size):
        at = frames[i : i + size]
        rel = lam[None, None] - lam0[at][:, :, None]  # (k, L, n, 2)
        d = np.linalg.norm(rel, axis=-1)
        signed = np.einsum("klna,kla->kln", rel, normals[at])
        for label, side in SIDES.items():
            on = np.sort(np.where(side * signed > cfg.gap, d, np.inf), axis=-1)
            count = np.isfinite(on).sum(axis=-1)
            if not (count >= LEAST_PER_TERM * terms).all():
                raise JumpcheckError(
                    f"fewer than {LEAST_PER_TERM * terms} nodes on the {label} side of a line point "
                    f"(the fit of degree {cfg.degree} needs them)",
                    field="track.lam0",
                )
            pick = np.minimum(count, PER_TERM * terms) - 1
            nearest = np.take_along_axis(on, pick[..., None], axis=-1)[..., 0]
            radius[i : i + size] = np.maximum(radius[i : i + size], nearest)
    return radius * (1 + 1e-9)


def exponents(degree: int, time_degree: int) -> np.ndarray:
    """The monomials ``u1^i u2^j τ^k`` of the fits: total degree <= ``degree``, ``k <=
    time_degree``, as rows (i, j, k), ordered by total degree. (A polynomial in λ whose
    coefficients are polynomials in t, ``i + j <= degree``, was tried: on a curved side behind
    an accelerating line its many mixed terms, poorly determined one-sided, made X_ab five
    times worse.)"""
    rows = [
        (i, j, k)
        for total in range(degree + 1)
        for k in range(min(total, time_degree) + 1)
        for i in range(total - k, -1, -1)
        for j in (total - k - i,)
    ]
    return np.array(rows, dtype=int)


def time_windows(m: int, frames: np.ndarray, size: int) -> np.ndarray:
    """The frames of each frame's time window (k × size): centred, shifted at the record's ends."""
    start = np.clip(frames - size // 2, 0, m - size)
    return start[:, None] + np.arange(size)[None, :]


def line_normals(lam0: np.ndarray, l: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(lam0_l, lam0_ll, n)`` per frame and point: ∂lλ0, ∂l²λ0 (second-order differences in l)
    and the unit material normal ``n = (∂lλ0², -∂lλ0¹)/|∂lλ0|``, which points to the plus side:
    ``ν_a ∝ ε_ab ∂lλ0^b`` (ν = θ × N, N = X_1 × X_2), so the plus side, ``λ0 + ε ν^a``, is
    where ``n·(λ - λ0) > 0`` (docs/reference/spec.md §1)."""
    lam0_l = np.gradient(lam0, l, axis=1, edge_order=2)
    lam0_ll = np.gradient(lam0_l, l, axis=1, edge_order=2)
    size = np.linalg.norm(lam0_l, axis=-1)
    if not (size > 0).all():
        j, p = np.unravel_index(int(np.argmax(~(size > 0))), size.shape)
        raise JumpcheckError(
            "two consecutive points of the line coincide: no tangent ∂lλ0",
            field="track.lam0",
            index=(int(j), int(p)),
        )
    n = np.stack([lam0_l[..., 1], -lam0_l[..., 0]], axis=-1) / size[..., None]
    return lam0_l, lam0_ll, n


#: entries of the largest array of a chunk of frames (the design matrix): bounds the memory
CHUNK_ENTRIES = 4_000_000


def neighbours(lam: np.ndarray, centres: np.ndarray, radius: Any) -> tuple[np.ndarray, np.ndarray]:
    """The nodes within ``radius`` of each centre (…, 2): their indices (…, C), padded, and
    whether each is one (…, C); C is the largest count."""
    d = np.linalg.norm(centres[..., None, :] - lam, axis=-1)
    inside = d <= np.asarray(radius)[..., None]
    C = max(int(inside.sum(axis=-1).max()), 1)
    order = np.argsort(np.where(inside, d, np.inf), axis=-1, kind="stable")[..., :C]
    return order, np.take_along_axis(inside, order, axis=-1)


@dataclass(frozen=True)
class _Window:
    """One chunk of frames: the nodes near each line point, their design matrix and data."""

    #: frames of the chunk (k,), and their time windows (k, T)
    frames: np.ndarray
    window: np.ndarray
    #: node indices (k, L, C), their distance to the point (k, L, C), their signed distance to
    #: the line at each frame of the window (k, L, C, T), whether each is a node (k, L, C)
    index: np.ndarray
    distance: np.ndarray
    signed: np.ndarray
    valid: np.ndarray
    #: the monomials (k, L, C, T, terms) and the fitted components (k, L, C, T, components)
    A: np.ndarray
    Y: np.ndarray


def _window(
    doc: Document,
    cfg: _Config,
    data: np.ndarray,
    normals: np.ndarray,
    frames: np.ndarray,
    window: np.ndarray,
    exps: np.ndarray,
    scale_t: float,
    outer: np.ndarray,
) -> _Window:
    f, lam0 = doc.fields, doc.track.lam0
    centres = lam0[frames]  # (k, L, 2)
    index, valid = neighbours(f.lam, centres, outer)
    rel = f.lam[index] - centres[:, :, None, :]  # (k, L, C, 2)
    distance = np.linalg.norm(rel, axis=-1)
    at = np.einsum("klca,ktla->klct", f.lam[index], normals[window])
    signed = at - np.einsum("ktla,ktla->klt", lam0[window], normals[window])[:, :, None, :]
    u = rel / outer[..., None, None]
    tau = (f.t[window] - f.t[frames][:, None]) / scale_t  # (k, T)
    u1, u2 = u[..., 0][..., None], u[..., 1][..., None]
    tt = tau[:, None, None, :]
    cols = [u1**i * u2**j * tt**k for i, j, k in exps]
    A = np.stack(np.broadcast_arrays(*cols), axis=-1)
    Y = data[window[:, None, None, :], index[..., None]]
    return _Window(frames, window, index, distance, signed, valid, A, Y)


@dataclass(frozen=True)
class _Fit:
    """One side's polynomial at one radius: coefficients (k, L, terms, components), their
    standard errors, and the number of node samples each fit used (k, L)."""

    coef: np.ndarray
    stderr: np.ndarray
    count: np.ndarray
    #: whether each fit is determined (more samples than terms, a well-conditioned system)
    ok: np.ndarray


def _fit(win: _Window, side: float, radius: np.ndarray, gap: float, terms: int) -> _Fit:
    """The one-sided least-squares fit of every component at once with the first ``terms``
    monomials, batched over the chunk's frames and line points: the normal equations of the
    column-scaled design, for the data less a constant (their mean at the nearest node over the
    time window, added back to the value), with one step of refinement on the residuals (the
    corrected semi-normal equations: without it, the squared condition number cost a boost of
    10⁴ four digits of E; a batched QR costs ten times the time)."""
    w = (win.valid & (win.distance <= radius[..., None]))[..., None] & (side * win.signed > gap)
    w = w.astype(float)
    A = win.A[..., :terms]
    base = win.Y[:, :, 0].mean(axis=2)  # (k, L, components)
    Y = win.Y - base[:, :, None, None]
    M = np.einsum("klcta,klctb->klab", w[..., None] * A, A)
    count = w.sum(axis=(2, 3))
    diag = np.sqrt(np.einsum("klaa->kla", M))
    unit = np.where(diag > 0, diag, 1.0)
    scaled = M / unit[..., :, None] / unit[..., None, :]
    eig = np.linalg.eigvalsh(scaled)
    ok = (count > terms) & (eig[..., 0] > 1e-12 * eig[..., -1]) & (diag > 0).all(axis=-1)
    safe = np.where(ok[..., None, None], scaled, np.eye(terms))
    inverse = np.linalg.inv(safe) / unit[..., :, None] / unit[..., None, :]
    wA = w[..., None] * A
    coef = inverse @ np.einsum("klcta,klcti->klai", wA, Y)
    r = Y - np.einsum("klcta,klai->klcti", A, coef)
    coef += inverse @ np.einsum("klcta,klcti->klai", wA, r)
    r = Y - np.einsum("klcta,klai->klcti", A, coef)
    dof = np.maximum(count - terms, 1.0)
    s2 = np.einsum("klct,klcti->kli", w, r * r) / dof[..., None]
    stderr = np.sqrt(np.einsum("klaa->kla", inverse)[..., :, None] * s2[..., None, :])
    coef[:, :, 0] += base
    return _Fit(coef, stderr, count, ok)


@dataclass(frozen=True)
class _Layout:
    """Where each fitted field's components sit in the data (a slice each), and the scales that
    turn coefficients into derivatives."""

    slices: dict[str, slice]
    #: the monomials of degree + 1 (the truncation's fit); the fits of degree take the first
    #: ``terms`` (:func:`exponents` lists them by total degree)
    exps: np.ndarray
    terms: int
    #: the outer radius of each fit (k, L, 1): the unit of the fits' λ
    outer: np.ndarray
    scale_t: float

    def term(self, i: int, j: int, k: int) -> int:
        return int(np.flatnonzero((self.exps == (i, j, k)).all(axis=1))[0])

    def derivative(self, coef: np.ndarray, name: str, order: tuple[int, int, int]) -> np.ndarray:
        """∂1^i ∂2^j ∂t^k of field ``name`` at the line point (…, components)."""
        i, j, k = order
        factor = _factorials(order) / (self.outer ** (i + j) * self.scale_t**k)
        return coef[..., self.term(i, j, k), self.slices[name]] * factor


def _factorials(order: tuple[int, int, int]) -> float:
    out = 1.0
    for x in order:
        for q in range(2, x + 1):
            out *= q
    return out


#: side -> sign of the signed distance to the line on it
SIDES = {"plus": 1.0, "minus": -1.0}


def _specs(velocity: str) -> dict[str, tuple[str, Any]]:
    """Each limit: the field fitted and the derivative orders (λ1, λ2, t), nested as its axes
    (``X_a[a]``, ``X_ab[a][b]``); the velocities from ``fields.X_t``' fit when given, else
    from the terms in t of the position's."""
    k = 0 if velocity == "X_t" else 1
    return {
        "X": ("X", (0, 0, 0)),
        "X_a": ("X", [(1, 0, 0), (0, 1, 0)]),
        "X_t": (velocity, (0, 0, k)),
        "sigma": ("sigma", (0, 0, 0)),
        "X_tt": (velocity, (0, 0, k + 1)),
        "X_ta": (velocity, [(1, 0, k), (0, 1, k)]),
        "X_ab": ("X", [[(2, 0, 0), (1, 1, 0)], [(1, 1, 0), (0, 2, 0)]]),
    }


def _limit(layout: _Layout, coef: np.ndarray, name: str, orders: Any) -> np.ndarray:
    """A limit's values (k, L, …): nested orders stacked as axes before the components."""
    if isinstance(orders, tuple):
        return layout.derivative(coef, name, orders)
    parts = [_limit(layout, coef, name, o) for o in orders]
    return np.stack(parts, axis=2)


def _side_limits(
    layout: _Layout, main: _Fit, outer: _Fit, higher: _Fit, velocity: str
) -> dict[str, tuple[np.ndarray, ...]]:
    """Each limit of one side: its value at the main radius and its uncertainty, in quadrature
    the standard error of the fit, the change to the outer radius and the change to the next
    degree (truncation; none where that fit is not determined)."""
    specs: dict[str, tuple[str, Any]] = dict(_specs(velocity))
    if "mu" in layout.slices:
        specs["mu"] = ("mu", (0, 0, 0))
    determined = higher.ok[..., None]
    out: dict[str, tuple[np.ndarray, ...]] = {}
    for name, (field, orders) in specs.items():
        value = _limit(layout, main.coef, field, orders)
        spread = value - _limit(layout, outer.coef, field, orders)
        truncation = value - _limit(layout, higher.coef, field, orders)
        truncation = np.where(determined.reshape(determined.shape + (1,) * (value.ndim - 3)), truncation, 0.0)
        stat = _limit(layout, main.stderr, field, orders)
        out[name] = (value, np.sqrt(stat * stat + spread * spread + truncation * truncation))
    if "mu" in out:
        out["mu"] = (out["mu"][0][..., 0], out["mu"][1][..., 0])
    value, delta = out["sigma"]
    out["sigma"] = (value.reshape(*value.shape[:-1], 2, 2), delta.reshape(*delta.shape[:-1], 2, 2))
    return out


def _data(doc: Document) -> tuple[np.ndarray, dict[str, slice]]:
    """Every fitted field of every node and frame as one array (m, n, components), and where
    each field sits in it."""
    f = doc.fields
    parts = [("X", f.X)]  # (planar vectors come promoted with z = 0 by the validation)
    if f.X_t is not None:
        parts.append(("X_t", f.X_t))
    parts.append(("sigma", f.sigma.reshape(*f.sigma.shape[:2], 4)))
    if f.mu is not None:
        parts.append(("mu", f.mu[..., None]))
    slices, start = {}, 0
    for name, values in parts:
        slices[name] = slice(start, start + values.shape[-1])
        start += values.shape[-1]
    return np.concatenate([v for _, v in parts], axis=-1), slices


def _too_few(fit: _Fit, label: str, frames: np.ndarray, radius: np.ndarray, terms: int) -> JumpcheckError:
    k, p = np.unravel_index(int(np.argmax(~fit.ok)), fit.ok.shape)
    count = int(fit.count[k, p])
    return JumpcheckError(
        f"too few nodes near the line on the {label} side at frame {int(frames[k])}, point {int(p)}: "
        f"{count} node samples within the radius {float(radius[k, p]):.4g} for {terms} terms, or all on "
        "a line (give a larger radius or window, or more nodes)",
        field="track.lam0",
        index=(int(frames[k]), int(p)),
    )


def _chunk(
    doc: Document,
    cfg: _Config,
    layout: _Layout,
    data: np.ndarray,
    normals: np.ndarray,
    frames: np.ndarray,
    window: np.ndarray,
    radii: tuple[np.ndarray, np.ndarray],
) -> dict[str, dict[str, tuple[np.ndarray, ...]]]:
    """Both sides' limits at a chunk of frames, whose radii are ``radii`` (k, L each)."""
    radius, outer_radius = radii
    win = _window(doc, cfg, data, normals, frames, window, layout.exps, layout.scale_t, outer_radius)
    layout = dataclasses.replace(layout, outer=outer_radius[..., None])
    velocity = "X_t" if "X_t" in layout.slices else "X"
    out = {}
    for label, side in SIDES.items():
        main = _fit(win, side, radius, cfg.gap, layout.terms)
        if not main.ok.all():
            raise _too_few(main, label, frames, radius, layout.terms)
        outer = _fit(win, side, outer_radius, cfg.gap, layout.terms)
        higher = _fit(win, side, radius, cfg.gap, layout.exps.shape[0])
        out[label] = _side_limits(layout, main, outer, higher, velocity)
        out[label]["count"] = (main.count, outer.count, higher.ok.astype(float))
    return out


def _chunk_frames(doc: Document, cfg: _Config, terms: int) -> int:
    """Frames per chunk: the design matrix of a chunk holds about :data:`CHUNK_ENTRIES` entries."""
    f, L = doc.fields, doc.track.lam0.shape[1]
    index, _ = neighbours(f.lam, doc.track.lam0[:1], float(cfg.radii[1].max()))
    per_frame = L * max(index.shape[-1] * cfg.time_window * (terms + 3 + 4), f.lam.shape[0])
    return max(1, CHUNK_ENTRIES // per_frame)


def _limits(
    doc: Document, cfg: _Config, frames: np.ndarray, normals: np.ndarray
) -> tuple[dict[str, dict[str, tuple[np.ndarray, ...]]], _Layout]:
    """Both sides' limits at every selected frame (k, L, …), chunk by chunk."""
    f = doc.fields
    data, slices = _data(doc)
    m = f.t.shape[0]
    scale_t = float(np.median(np.diff(f.t))) * (cfg.time_window - 1) / 2
    exps = exponents(cfg.degree + 1, cfg.time_degree)
    terms = exponents(cfg.degree, cfg.time_degree).shape[0]
    layout = _Layout(slices, exps, terms, np.ones((1, 1, 1)), scale_t)
    windows = time_windows(m, frames, cfg.time_window)
    size = _chunk_frames(doc, cfg, layout.exps.shape[0])
    parts = [
        _chunk(
            doc,
            cfg,
            layout,
            data,
            normals,
            frames[i : i + size],
            windows[i : i + size],
            (cfg.radii[0][i : i + size], cfg.radii[1][i : i + size]),
        )
        for i in range(0, frames.size, size)
    ]
    joined = {
        label: {
            name: tuple(
                np.concatenate([p[label][name][q] for p in parts]) for q in range(len(parts[0][label][name]))
            )
            for name in parts[0][label]
        }
        for label in SIDES
    }
    return joined, layout


def track_rates(doc: Document, cfg: _Config, frames: np.ndarray) -> dict[str, np.ndarray]:
    """``lam0_dot`` and ``lam0_ddot`` (k, L, 2), ∂t and ∂t² of λ0 at fixed l, from a polynomial
    of ``time_degree`` in t over each frame's time window (:func:`._fit.fit`), and their standard
    errors from the fit's residuals."""
    t, lam0 = doc.fields.t, doc.track.lam0
    windows = time_windows(t.shape[0], frames, cfg.time_window)
    fitted = fit(t[windows] - t[frames][:, None], lam0[windows].reshape(*windows.shape, -1), cfg.time_degree)
    shape = (frames.size, lam0.shape[1], 2)
    return {
        "lam0_dot": fitted.derivative(1).reshape(shape),
        "lam0_ddot": fitted.derivative(2).reshape(shape),
        "lam0_dot_delta": fitted.stat_error(1).reshape(shape),
        "lam0_ddot_delta": fitted.stat_error(2).reshape(shape),
    }


def _curvature(
    side: dict[str, tuple[np.ndarray, ...]], lam0_l: np.ndarray, lam0_ll: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``X_ll = ∂lλ0^a ∂lλ0^b X_ab + ∂l²λ0^a X_a`` on one side (k, L, 3), and its uncertainty
    from those of X_ab and X_a (a bound: the terms' sizes added)."""
    (X_a, dX_a), (X_ab, dX_ab) = side["X_a"], side["X_ab"]
    value = np.einsum("kla,klb,klabi->kli", lam0_l, lam0_l, X_ab) + np.einsum("kla,klai->kli", lam0_ll, X_a)
    a, aa = np.abs(lam0_l), np.abs(lam0_ll)
    delta = np.einsum("kla,klb,klabi->kli", a, a, dX_ab) + np.einsum("kla,klai->kli", aa, dX_a)
    return value, delta


def _flat(value: np.ndarray) -> np.ndarray:
    """(k, L, …) -> (k·L, …): the samples, frame-major."""
    return value.reshape(value.shape[0] * value.shape[1], *value.shape[2:])


def _sides(
    tree: dict[str, Any],
    limits: dict[str, dict[str, tuple[np.ndarray, ...]]],
    lam0_l: np.ndarray,
    lam0_ll: np.ndarray,
) -> None:
    for label in SIDES:
        named = dict(limits[label])
        named.pop("count")
        named["X_ll"] = _curvature(named, lam0_l, lam0_ll)
        tree[label] = {name: _flat(v) for name, (v, _) in named.items()}
        tree[label]["uncertainty"] = {name: _flat(d) for name, (_, d) in named.items()}


def _tree(
    doc: Document,
    frames: np.ndarray,
    limits: dict[str, Any],
    rates: dict[str, np.ndarray],
    lam0_l: np.ndarray,
    lam0_ll: np.ndarray,
) -> dict[str, Any]:
    """The sheet jump tree (docs/reference/spec.md §2.2), a sample per frame and line point."""
    L = doc.track.lam0.shape[1]
    tree: dict[str, Any] = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": as_tree(doc.params, PARAMS),
        "jump": {
            "lam0_dot": _flat(rates["lam0_dot"]),
            "lam0_l": _flat(lam0_l),
            "lam0_ddot": _flat(rates["lam0_ddot"]),
            "t": np.repeat(doc.fields.t[frames], L),
            "uncertainty": {
                "lam0_dot": _flat(rates["lam0_dot_delta"]),
                "lam0_ddot": _flat(rates["lam0_ddot_delta"]),
            },
        },
    }
    if doc.name is not None:
        tree["name"] = doc.name
    _sides(tree, limits, lam0_l, lam0_ll)
    if doc.supplies is not None:
        declared = as_tree(doc.supplies, SHEET.fields["supplies"].inner)
        # per-frame declarations follow the frames that became samples, one per line point
        tree["supplies"] = {
            k: np.repeat(v[frames], L, axis=0) if v.shape[0] > 1 else v for k, v in declared.items()
        }
    if doc.tolerance is not None:
        tree["tolerance"] = as_tree(doc.tolerance, TOLERANCE)
    if getattr(doc, "units", None) is not None:
        tree["units"] = doc.units
    return tree


def _spacing_in_space(h: float, limits: dict[str, Any]) -> float:
    """The node spacing ``h`` in λ carried into space: times the median stretch ``|X_a|/√2``
    (Frobenius; 1 where the sheet is isometric to its coordinates) over both sides' limits, so
    that a change of the material coordinates (λ → 1000 λ) does not change it."""
    stretch = [np.linalg.norm(limits[label]["X_a"][0], axis=(-2, -1)) / np.sqrt(2.0) for label in SIDES]
    return float(h * np.median(np.concatenate([a.ravel() for a in stretch])))


def _info(
    doc: Document,
    cfg: _Config,
    frames: np.ndarray,
    limits: dict[str, Any],
    rates: dict[str, np.ndarray],
    l: np.ndarray,
) -> dict[str, Any]:
    """The ``extraction`` record: settings, frames, resolution, the track and the windows."""
    m, L = doc.fields.t.shape[0], doc.track.lam0.shape[1]
    windows = {
        label: {
            "samples_min": int(limits[label]["count"][0].min()),
            "samples_median": float(np.median(limits[label]["count"][0])),
            "samples_outer_median": float(np.median(limits[label]["count"][1])),
            # the share of fits whose next degree was determined (their truncation is in δ)
            "truncation_estimated": float(np.mean(limits[label]["count"][2])),
        }
        for label in SIDES
    }
    info: dict[str, Any] = {
        "from": "fields",
        "body": "sheet",
        "settings": cfg.describe(),
        "frames": {
            "total": m,
            "selected": int(frames.size),
            "used": int(frames.size),
            "skipped": 0,
            "samples": int(frames.size * L),
        },
        "frame_index": frames.tolist(),
        "samples": f"frame-major: sample f·{L} + p is point p of the f-th frame used",
        # the node spacing in space, the length on which measured positions are judged
        # (docs/reference/spec.md §9), and in λ (whose units are the user's: not a length)
        "resolution": {
            "h": _spacing_in_space(cfg.h, limits),
            "h_lam": cfg.h,
            "nodes": int(doc.fields.lam.shape[0]),
        },
        "track": {
            "symbol": "λ0",
            "method": f"given (track.lam0, {L} points along the line)",
            "points": L,
            "l": l.tolist(),
            "lam0_dot_mean": np.mean(rates["lam0_dot"], axis=(0, 1)).tolist(),
        },
        "windows": {
            "radius": {q: float(getattr(np, q)(cfg.radii[0])) for q in ("min", "median", "max")},
            "outer": {q: float(getattr(np, q)(cfg.radii[1])) for q in ("min", "median", "max")},
            "sides": windows,
        },
    }
    if getattr(doc, "recorder", None):
        info["recorder"] = doc.recorder
    return info


def sheet_from_fields(document: Any, settings: Any = None) -> SheetExtraction:
    """The sheet jump tree of a sheet's field document (:data:`DOCUMENT`; a tree or a validated
    document) with settings (:data:`SETTINGS`: a dict, the string extraction's
    :class:`~jumpcheck.extraction.Settings` or None). Bad input raises
    :class:`~jumpcheck.errors.JumpcheckError` naming the field or the setting."""
    doc: Document = document if isinstance(document, DOCUMENT.record) else validate(document, DOCUMENT)
    cfg = configure(doc, settings)
    m = doc.fields.t.shape[0]
    frames = np.arange(m)[cfg.frames]
    if frames.size == 0:
        raise JumpcheckError(f"selects no frame of {m}", field="frames")
    L = doc.track.lam0.shape[1]
    l = doc.track.l if doc.track.l is not None else np.arange(L, dtype=float)
    lam0_l, lam0_ll, normals = line_normals(doc.track.lam0, l)
    cfg = cfg.chosen(frames, L, lambda: auto_radius(doc, cfg, frames, normals))
    limits, _ = _limits(doc, cfg, frames, normals)
    rates = track_rates(doc, cfg, frames)
    tree = _tree(doc, frames, limits, rates, lam0_l[frames], lam0_ll[frames])
    info = _info(doc, cfg, frames, limits, rates, l)
    tree["extraction"] = info
    return SheetExtraction(tree, info, frames)


def extract_document(document: Any, settings: Any = None) -> SheetExtraction:
    """:func:`sheet_from_fields` of a validated document, as ``jumpcheck extract`` and on-the-fly
    extraction call it."""
    return sheet_from_fields(document, settings)


__all__ = [
    "DOCUMENT",
    "FIELDS",
    "SETTINGS",
    "TRACK",
    "SheetExtraction",
    "configure",
    "exponents",
    "extract_document",
    "line_normals",
    "neighbours",
    "node_spacing",
    "sheet_from_fields",
    "time_windows",
    "track_rates",
]
