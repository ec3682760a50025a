"""A sheet's line discontinuity extracted from fields at scattered material nodes.

The fields are generated here from the exact peel of a tape (inextensible, continuous across the
line): for λ¹ > λ0(t) flat on a table at rest and unstressed; for λ¹ < λ0(t) an arm leaving at
the peel angle θ with tension F along it, carried with the front,

    X = (λ0, λ², 0) + (λ0 - λ¹) (-cos θ, 0, sin θ),   X_t = λ̇0 (1 - cos θ, 0, sin θ),

and the anchors P, E and G are derived with sympy from eqs. ``momentumjumpsurf`` and
``energyjumpsurf`` (not from jumpcheck's code).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.errors import JumpcheckError
from jumpcheck.extraction.sheet import exponents, sheet_from_fields
from jumpcheck.writers import write_tree

MU, F, THETA, C, SIGMA_LINE = 0.5, 2.0, 1.1, 0.4, 0.3


def peel(
    *,
    nodes=400,
    frames=7,
    points=5,
    dt=0.05,
    accel=0.0,
    kappa=0.0,
    noise=0.0,
    seed=3,
    boost=None,
    K=None,
    X_t=True,
):
    """The peel's field document (module docstring) at scattered nodes of [-1, 1] × [-0.6, 0.6];
    with ``kappa`` the arm is a circle of that curvature in the x-z plane instead of straight."""
    rng = np.random.default_rng(seed)
    lam = np.column_stack([rng.uniform(-1, 1, nodes), rng.uniform(-0.6, 0.6, nodes)])
    t = (np.arange(frames) - frames // 2) * dt
    lam0 = 0.02 + C * t + 0.5 * accel * t**2
    speed = C + accel * t
    arm = lam[None, :, 0] < lam0[:, None]  # (m, n): the peeled side
    s = np.maximum(lam0[:, None] - lam[None, :, 0], 0.0)  # arc length along the arm from the front
    phi = THETA + kappa * s
    out = np.stack([-np.cos(phi), 0 * s, np.sin(phi)], -1)  # the arm's tangent γ'(s)
    if kappa:
        gamma = np.stack([np.sin(THETA) - np.sin(phi), 0 * s, np.cos(THETA) - np.cos(phi)], -1) / kappa
    else:
        gamma = s[..., None] * out
    flat = np.stack(np.broadcast_arrays(lam[None, :, 0], lam[None, :, 1], 0.0 * t[:, None]), -1)
    front = np.stack(np.broadcast_arrays(lam0[:, None], lam[None, :, 1], 0.0 * lam[None, :, 0]), -1)
    X = np.where(arm[..., None], front + gamma, flat)
    V = np.where(arm[..., None], speed[:, None, None] * (np.array([1.0, 0, 0]) + out), 0.0)
    sigma = np.zeros((frames, nodes, 2, 2))
    sigma[..., 0, 0] = np.where(arm, F, 0.0)
    sigma[..., 1, 1] = SIGMA_LINE
    line = np.stack(np.broadcast_arrays(lam0[:, None], np.linspace(-0.3, 0.3, points)[None, :]), -1)
    if boost is not None:
        X, V = X + t[:, None, None] * np.asarray(boost), V + np.asarray(boost)
    if K is not None:
        K = np.asarray(K, dtype=float)
        lam, line = lam @ K.T, line @ K.T
        sigma = np.einsum("ac,mncd,bd->mnab", K, sigma, K)
    if noise:
        X = X + noise * rng.standard_normal(X.shape)
        V = V + noise * rng.standard_normal(V.shape)
    fields = {"lam": lam, "t": t, "X": X, "sigma": sigma, **({"X_t": V} if X_t else {})}
    return {
        "jumpcheck": 1,
        "kind": "fields",
        "body": "sheet",
        "params": {"mu": MU},
        "fields": fields,
        "track": {"lam0": line},
    }


@pytest.fixture(scope="module")
def anchors():
    """P, E, and G with the table as the agent, from the paper's brackets (sympy)."""
    import sympy as sp

    th, c, Fs, mu = sp.symbols("theta c F mu", positive=True)
    X_1 = sp.Matrix([sp.cos(th), 0, -sp.sin(th)])  # ∂1X on the arm (minus side); ν_a = (1, 0)
    X_t = c * sp.Matrix([1 - sp.cos(th), 0, sp.sin(th)])
    V_n = c  # lam0_dot^a nu_a
    # momentumjumpsurf and energyjumpsurf: [[Q]] = Q+ - Q-, the table (plus) at rest, unstressed
    P = -(Fs * X_1 + mu * V_n * X_t)
    W = -(Fs * X_1.dot(X_t) + sp.Rational(1, 2) * mu * V_n * X_t.dot(X_t))
    E = W - sp.Rational(1, 2) * P.dot(X_t)
    assert sp.simplify(E - Fs * c * (1 - sp.cos(th)) / 2) == 0
    G = W / V_n  # agent: the table, at rest (A = W)
    assert sp.simplify(G - (Fs - mu * c**2) * (1 - sp.cos(th))) == 0
    values = {th: THETA, Fs: F, mu: MU}

    def at(speed):
        return {
            "P": np.array(P.subs({**values, c: speed}), dtype=float).ravel(),
            "E": float(E.subs({**values, c: speed})),
            "G": float(G.subs({**values, c: speed})),
        }

    return at


def checked(tree, **options):
    report = jumpcheck.check(tree, **options)
    case = report.to_dict()["cases"][0]
    return report, case, {c["id"]: c for c in case["checks"]}


def test_steady_peel_recovers_its_limits_and_supplies(anchors):
    result = sheet_from_fields(peel())
    tree, want = result.tree, anchors(C)
    minus = tree["minus"]
    np.testing.assert_allclose(
        minus["X_a"][:, 0], np.broadcast_to([np.cos(THETA), 0, -np.sin(THETA)], (35, 3)), atol=1e-10
    )
    np.testing.assert_allclose(
        minus["X_t"],
        np.broadcast_to(C * np.array([1 - np.cos(THETA), 0, np.sin(THETA)]), (35, 3)),
        atol=1e-10,
    )
    np.testing.assert_allclose(tree["plus"]["X_t"], 0, atol=1e-10)
    np.testing.assert_allclose(minus["sigma"][:, 0, 0], F, atol=1e-10)
    np.testing.assert_allclose(tree["jump"]["lam0_dot"], np.broadcast_to([C, 0], (35, 2)), atol=1e-10)
    np.testing.assert_allclose(tree["jump"]["lam0_l"], np.broadcast_to([0, 0.15], (35, 2)), atol=1e-12)
    _, case, checks = checked(tree, expect={"P": want["P"].tolist(), "E": want["E"]}, agent="plus")
    assert checks["momentum"]["status"] == checks["energy"]["status"] == "pass"
    sup = case["supplies"]
    np.testing.assert_allclose(sup["P"]["mean"], want["P"], atol=1e-10)
    assert sup["E"]["mean"] == pytest.approx(want["E"], abs=1e-10)
    assert sup["G"]["mean"] == pytest.approx(want["G"], abs=1e-10)  # Kendall's peel with inertia
    # every term of acceleration_compatibility vanishes: a residual at rounding, whatever the verdict
    assert checks["acceleration_compatibility"]["max_residual"] < 1e-10
    assert result.info["resolution"]["nodes"] == 400
    assert result.info["frames"]["used"] == 7


def declare(doc, anchors, a):
    """The peel's supplies declared frame by frame: they follow the front's speed c + a t."""
    speed = C + a * doc["fields"]["t"]
    doc["supplies"] = {"P": np.array([anchors(v)["P"] for v in speed]), "E": [anchors(v)["E"] for v in speed]}
    return doc


def test_accelerating_line_passes_acceleration_compatibility(anchors):
    a = 1.5
    doc = declare(peel(accel=a, X_t=False), anchors, a)
    tree = sheet_from_fields(doc).tree
    np.testing.assert_allclose(tree["jump"]["lam0_ddot"], np.broadcast_to([a, 0], (35, 2)), atol=1e-8)
    arm = a * np.array([1 - np.cos(THETA), 0, np.sin(THETA)])
    np.testing.assert_allclose(tree["minus"]["X_tt"], np.broadcast_to(arm, (35, 3)), atol=1e-8)
    assert np.shape(tree["supplies"]["P"]) == (35, 3)
    report, _, checks = checked(tree)
    acc = checks["acceleration_compatibility"]
    assert acc["status"] == "pass" and acc["max_residual"] < 1e-9
    assert checks["momentum"]["status"] == checks["energy"]["status"] == "pass"
    assert report.exit_code == 0


def test_a_curved_arm_behind_an_accelerating_line_is_measured_within_its_uncertainty(anchors):
    """X = front + γ(λ0(t) − λ¹) on a circle: X_ab = γ''(0) = κ (sin θ, 0, cos θ) and X_ta =
    −λ̇0 γ''(0) are not zero, and not polynomials: the fits carry truncation, which δ measures."""
    a, kappa = 1.5, 1.5
    doc = declare(peel(nodes=1000, accel=a, kappa=kappa), anchors, a)
    tree = sheet_from_fields(doc, {"degree": 3}).tree
    minus = tree["minus"]
    X_11 = kappa * np.array([np.sin(THETA), 0, np.cos(THETA)])
    error = np.abs(minus["X_ab"][:, 0, 0] - X_11)
    assert error.max() < 0.05 * kappa
    assert np.mean(error <= 3 * minus["uncertainty"]["X_ab"][:, 0, 0]) > 0.9
    speed = np.repeat(C + a * doc["fields"]["t"], 5)
    X_t1 = -speed[:, None] * X_11
    assert np.abs(minus["X_ta"][:, 0] - X_t1).max() < 0.05 * kappa
    _, _, checks = checked(tree)
    for check in ("acceleration_compatibility", "momentum", "energy", "velocity_compatibility"):
        assert checks[check]["status"] == "pass", check


@pytest.mark.parametrize(
    ("name", "bias", "expected"),
    [
        ("X_tt", np.array([0.0, 0.0, 0.05]), 0.05),
        # X_ab enters as lam0_dot^a lam0_dot^b X_ab: λ̇¹² d, largest at the fastest frame
        ("X_ab", np.array([0.0, 0.0, 0.05]), (C + 1.5 * 0.15) ** 2 * 0.05),
        # X_ta enters twice, 2 λ̇¹ d
        ("X_ta", np.array([0.0, 0.0, 0.05]), 2 * (C + 1.5 * 0.15) * 0.05),
    ],
)
def test_a_biased_second_order_fit_fails(name, bias, expected):
    tree = sheet_from_fields(peel(accel=1.5)).tree
    minus = tree["minus"]
    if name == "X_tt":
        minus[name] = minus[name] + bias
    elif name == "X_ab":
        minus[name] = minus[name].copy()
        minus[name][:, 0, 0] += bias
    else:
        minus[name] = minus[name].copy()
        minus[name][:, 0] += bias
    _, _, checks = checked(tree, rtol=1e-6)  # exact data: the residual is at rounding without the bias
    acc = checks["acceleration_compatibility"]
    assert acc["status"] == "fail"
    assert acc["max_residual"] == pytest.approx(expected, rel=1e-7)


@pytest.mark.parametrize(("speed", "tol_P", "tol_E"), [(30.0, 1e-10, 1e-10), (1e4, 1e-8, 1e-5)])
def test_galilean_boost_leaves_P_and_E_unchanged(speed, tol_P, tol_E):
    """Up to a boost of 10⁴ (the data's speeds are 0.4): the fits' rounding grows with the
    positions' size, E's with |P||C| as well (E = W - ½P·(X_t+ + X_t-) cancels terms of that size)."""
    at_rest = checked(sheet_from_fields(peel()).tree)[1]["supplies"]
    boosted = checked(sheet_from_fields(peel(boost=[speed, -0.7 * speed, 0.3 * speed])).tree)[1]["supplies"]
    np.testing.assert_allclose(boosted["P"]["mean"], at_rest["P"]["mean"], atol=tol_P)
    assert boosted["E"]["mean"] == pytest.approx(at_rest["E"]["mean"], abs=tol_E)
    assert boosted["D"]["mean"] == pytest.approx(at_rest["D"]["mean"], abs=tol_E)


def test_a_linear_change_of_material_coordinates_leaves_the_physics_unchanged():
    base = sheet_from_fields(peel(accel=1.5)).tree
    K = [[1.3, 0.4], [-0.2, 0.9]]
    moved = sheet_from_fields(peel(accel=1.5, K=K)).tree
    np.testing.assert_allclose(
        moved["jump"]["lam0_dot"], base["jump"]["lam0_dot"] @ np.transpose(K), atol=1e-9
    )
    a, b = checked(base)[1], checked(moved)[1]
    for q in ("P", "E", "W", "D"):
        np.testing.assert_allclose(b["supplies"][q]["mean"], a["supplies"][q]["mean"], atol=1e-9)
    by_id = {c["id"]: c for c in b["checks"]}
    assert by_id["acceleration_compatibility"]["status"] == "pass"


def test_reversing_l_swaps_the_sides_and_keeps_P_and_E():
    doc = peel()
    reversed_doc = {**doc, "track": {"lam0": doc["track"]["lam0"][:, ::-1].copy()}}
    a, b = sheet_from_fields(doc).tree, sheet_from_fields(reversed_doc).tree
    np.testing.assert_allclose(b["plus"]["X_t"], a["minus"]["X_t"], atol=1e-10)  # the arm is plus now
    sa, sb = checked(a)[1]["supplies"], checked(b)[1]["supplies"]
    np.testing.assert_allclose(sb["P"]["mean"], sa["P"]["mean"], atol=1e-10)
    assert sb["E"]["mean"] == pytest.approx(sa["E"]["mean"], abs=1e-10)


@pytest.mark.parametrize("seed", [0, 1])
def test_noisy_field_passes_the_true_supplies_and_fails_them_half_off(anchors, seed):
    tree = sheet_from_fields(peel(nodes=600, frames=15, noise=5e-4, seed=seed)).tree
    assert np.median(tree["minus"]["uncertainty"]["X_a"]) > 1e-4  # the noise is measured
    want = anchors(C)
    for factor, status in ((1.0, "pass"), (1.5, "fail"), (0.5, "fail")):
        expect = {"P": (factor * want["P"]).tolist(), "E": factor * want["E"]}
        _, _, checks = checked(tree, expect=expect)
        assert (checks["momentum"]["status"], checks["energy"]["status"]) == (status, status), factor


def test_the_batched_fit_is_least_squares_at_each_point():
    """An explicit loop (np.linalg.lstsq per line point and frame) gives the same limits."""
    doc = peel(nodes=300, frames=7, noise=1e-3, seed=5)
    settings = {"radius": 0.3, "outer": 0.45, "degree": 2, "time_window": 5}
    tree = sheet_from_fields(doc, settings).tree
    f, line = doc["fields"], doc["track"]["lam0"]
    exps = exponents(2, 2)
    scale_t = 0.05 * 2
    for j, p in ((0, 0), (3, 2), (6, 4)):
        frames = np.clip(j - 2, 0, 2) + np.arange(5)  # centred, shifted at the record's ends
        rows, values = [], []
        for q in frames:
            for i in range(f["lam"].shape[0]):
                d = f["lam"][i] - line[j, p]
                signed = f["lam"][i, 0] - line[q, p, 0]  # the line along +λ²: plus is λ¹ > λ0
                if np.hypot(*d) <= 0.3 and signed < 0:
                    u, tau = d / 0.45, (f["t"][q] - f["t"][j]) / scale_t
                    rows.append([u[0] ** a * u[1] ** b * tau**k for a, b, k in exps])
                    values.append(f["X"][q, i])
        coef = np.linalg.lstsq(np.array(rows), np.array(values), rcond=None)[0]
        X_1 = coef[list(map(tuple, exps)).index((1, 0, 0))] / 0.45
        np.testing.assert_allclose(tree["minus"]["X_a"][j * 5 + p, 0], X_1, atol=1e-10)
        np.testing.assert_allclose(tree["minus"]["X"][j * 5 + p], coef[0], atol=1e-12)


def _written(tmp_path, tree, name="bad.npz"):
    path = tmp_path / name
    write_tree(tree, path)
    return str(path)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d["fields"].update(X=d["fields"]["X"][:, :-1]), "fields.X"),
        (lambda d: d["fields"]["sigma"].__setitem__((2, 5, 0, 0), np.nan), "fields.sigma"),
        (lambda d: d["track"].update(lam0=d["track"]["lam0"][:, :2]), "track.lam0"),
        (lambda d: d["track"].update(lam0=d["track"]["lam0"][:-1]), "track.lam0"),
        (lambda d: d["fields"]["sigma"].__setitem__((1, 3, 0, 1), 1.0), "fields.sigma"),
        (lambda d: d["params"].update(mu=-1.0), "params.mu"),
    ],
)
def test_bad_documents_are_one_line_naming_the_field(tmp_path, edit, field):
    doc = peel(nodes=200, frames=5)
    edit(doc)
    result = CliRunner().invoke(main, ["validate", _written(tmp_path, doc)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f": {field}" in lines[0], result.stderr


def test_too_few_nodes_near_the_line_is_refused_naming_the_track():
    with pytest.raises(JumpcheckError, match="too few nodes near the line") as err:
        sheet_from_fields(peel(nodes=200, frames=5), {"radius": 0.05})
    assert err.value.field == "track.lam0"
    with pytest.raises(JumpcheckError) as err:
        sheet_from_fields(peel(nodes=200, frames=5), {"windwo": 3})
    assert err.value.field == "windwo"


def test_the_cli_extracts_and_validates_a_sheet_field_document(tmp_path, anchors):
    doc = declare(peel(accel=1.5), anchors, 1.5)
    path = _written(tmp_path, doc, "peel.npz")
    out = tmp_path / "jump.json"
    result = CliRunner().invoke(main, ["extract", path, "-o", str(out), "--degree", "2"])
    assert result.exit_code == 0, result.output
    tree = json.loads(out.read_text())
    assert tree["body"] == "sheet" and tree["extraction"]["settings"]["degree"] == 2
    assert {"X_tt", "X_ta", "X_ab", "uncertainty"} <= set(tree["plus"])
    result = CliRunner().invoke(main, ["validate", str(out), "--format", "json"])
    assert result.exit_code == 0, result.output
    result = CliRunner().invoke(main, ["validate", path])
    assert result.exit_code == 0, result.output


def test_the_command_line_settings_apply_in_node_spacings(tmp_path):
    path = _written(tmp_path, peel(nodes=300, frames=5), "peel.npz")
    out = tmp_path / "jump.json"
    result = CliRunner().invoke(main, ["extract", path, "-o", str(out), "--window", "9", "--gap", "1"])
    assert result.exit_code == 0, result.stderr
    info = json.loads(out.read_text())["extraction"]
    h = info["resolution"]["h_lam"]
    assert info["settings"]["radius"] == pytest.approx(9 * h, rel=1e-5)
    assert info["settings"]["gap"] == 1.0  # as given: in node spacings, so the record can be reused
    assert info["settings"]["outer"] == pytest.approx(18 * h, rel=1e-5)
    result = CliRunner().invoke(main, ["extract", path, "--block", "4"])
    assert result.exit_code == 2 and "block" in result.stderr
    result = CliRunner().invoke(main, ["plot", path, "--frame", "1", "-o", str(tmp_path / "f.png")])
    assert result.exit_code == 2 and "--frame" in result.stderr


def test_a_resolution_series_of_the_curved_peel_converges_to_the_anchor(tmp_path, anchors):
    """Three runs at 300, 600 and 1200 nodes, the window a fixed number of node spacings: P and
    E converge at about second order and extrapolate to the peel's."""
    paths = []
    for n in (300, 600, 1200):
        paths.append(_written(tmp_path, peel(nodes=n, kappa=1.5, seed=31), f"curved-{n}.npz"))
    want = anchors(C)
    args = ["converge", *paths, "--window", "10", "--expect", f"E={want['E']!r}", "--format", "json"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.stderr
    series = json.loads(result.stdout)["supplies"]
    P, E = series["P"], series["E"]
    assert P["convergence"][0] == P["convergence"][2] == E["convergence"] == "monotone"
    assert 1.0 < E["observed_order"] < 3.0
    np.testing.assert_allclose(P["extrapolated"], want["P"], atol=0.01)
    assert E["extrapolated"] == pytest.approx(want["E"], abs=0.002)
    assert abs(E["values"][0] - want["E"]) > abs(E["extrapolated"] - want["E"])  # extrapolation helps


@pytest.mark.parametrize("scale", [1.0, 1e3])
def test_a_torn_line_fails_position_whatever_the_units_of_the_material_coordinates(scale):
    """X jumps by 0.02 across the line (a tear). The measured ``position`` is judged on the node
    spacing in space, 2 h |X_a|: a change of the material coordinates λ → 1000 λ (the same
    sheet, the same tear) must not widen it a thousandfold and pass the tear."""
    doc = peel(nodes=400)
    f = doc["fields"]
    arm = f["lam"][None, :, 0] < (0.02 + C * f["t"])[:, None]
    f["X"] = f["X"] + np.where(arm[..., None], [0.0, 0.0, 0.02], 0.0)
    K = scale * np.eye(2)
    f["lam"], doc["track"]["lam0"] = f["lam"] @ K.T, doc["track"]["lam0"] @ K.T
    f["sigma"] = np.einsum("ac,mncd,bd->mnab", K, f["sigma"], K)
    result = sheet_from_fields(doc)
    position = checked(result.tree)[2]["position"]
    assert position["status"] == "fail"
    assert position["max_residual"] == pytest.approx(0.02, rel=1e-9)
    resolution = result.info["resolution"]
    assert resolution["h_lam"] == pytest.approx(scale * 0.03505, rel=1e-3)
    assert resolution["h"] == pytest.approx(0.03505, rel=1e-3)  # |X_a|/√2 = 1: isometric sides


def test_a_resolution_series_reads_the_same_spacing_from_fields_and_from_their_extraction():
    """A resolution series compares node spacings: a sheet's field document gives its spacing
    in λ, so the jump document extracted from it must give the same (``resolution.h_lam``), not
    the spacing in space, or a series mixing the two would compare lengths in two units."""
    from jumpcheck.documents import parse
    from jumpcheck.resolution import _resolution

    doc = peel(nodes=300, frames=5, K=[[50.0, 0.0], [0.0, 50.0]])
    fields = parse(doc)
    extracted = parse(sheet_from_fields(fields).tree)
    assert _resolution(extracted) == _resolution(fields)
    assert _resolution(fields)[0] > 1.0  # (in λ; the spacing in space is 50 times smaller)
