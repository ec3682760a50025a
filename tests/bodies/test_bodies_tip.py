"""The sheet-tip body (docs/reference/spec.md §2.4): the anchors of the tip formulation, each number derived here
from its law (Rivlin and Thomas, the string limit of the trouser, Kendall's peel with inertia,
the knife's force through a 1/r field), the kernels against explicit loops, the string body as
an independent reference for strands, and the invariances (boosts to 1e4, rotations, linear
changes of material coordinates)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

import jumpcheck
from jumpcheck.bodies import for_document
from jumpcheck.bodies._base import boost, rotate
from jumpcheck.documents import parse
from jumpcheck.exact import tip as ex
from jumpcheck.invariance import proper_rotation
from jumpcheck.kernels import tip as k

#: anchors on exact data (docs/reference/spec.md §3): to 1e-12
EXACT = 1e-12


def evaluate(tree, agent="tip"):
    """The tip's supplies per sample (values), and G = A / adot, with ``agent``."""
    doc = parse(tree)
    body = for_document(doc)
    state = body.state(doc)
    ev = body.evaluate(state)
    sup = ev.supplies(agent)
    values = {name: q.value for name, q in sup.items()}
    values["G"] = values["A"] / values["adot"]
    return values, sup, state, body


def case(tree, **options):
    report = jumpcheck.check(tree, **options)
    assert not report.errors, report.errors
    (c,) = report.cases
    return report, c, {v.id: v.status.value for v in c.checks}


# ---- A1: quasi-static trouser tear (Rivlin and Thomas) ---------------------------------------


@pytest.mark.parametrize("c", [0.05, 0.8, 1e-6])
def test_trouser_tear_energy_release_rate_is_twice_the_leg_load_less_inertia(c):
    F, b, mu = 3.0, 0.5, 0.2
    values, *_ = evaluate(ex.trouser(F=F, b=b, mu=mu, c=c))
    expected = 2 * (F - mu * b * c**2)  # Rivlin-Thomas G = 2F/h, with the folds' momentum flux
    assert np.abs(values["G"] - expected).max() <= EXACT * expected
    assert np.abs(values["G_c"] - expected).max() <= EXACT * expected  # ideal: G_c = 2 gamma = G
    assert np.abs(values["J_e"] - expected).max() <= EXACT * expected
    assert np.abs(values["E"]).max() <= EXACT * expected * c
    assert np.abs(values["P"]).max() <= EXACT
    if c < 1e-3:
        assert abs(values["G"][0] - 2 * F) <= 2 * mu * b * c**2 + EXACT  # G -> 2F as c -> 0


def test_trouser_contour_fluxes_vanish_at_every_radius():
    tree = ex.trouser()
    _, _, state, _ = evaluate(tree)
    contours = state.contours
    assert contours.eps == (0.01, 0.05, 0.2)
    for c in range(3):
        P, W, M = k.contour_fluxes(**contours.part(c), lam0_dot=state.lam0_dot)
        assert np.abs(P.value).max() <= EXACT * P.scale.max()
        assert np.abs(W.value).max() <= EXACT * W.scale.max()
        assert np.abs(M.value).max() <= EXACT * M.scale.max()
    _, _, statuses = case(tree)
    assert set(statuses.values()) == {"pass"}  # every check applies to the trouser, and passes


# ---- A2: the dynamic trouser in the string limit ----------------------------------------------


@pytest.mark.parametrize("beta", [0.0, 0.7, 2.3])
@pytest.mark.parametrize("agent", ["tip", "arm:waist", "arm:upper", "arm:lower", "velocity"])
def test_dynamic_trouser_release_rate_for_any_agent_and_leg_tilt(beta, agent):
    F, m, c = 2.0, 0.3, 1.5
    tree = ex.dynamic_trouser(F=F, m=m, c=c, beta=beta)
    if agent == "velocity":
        tree["tip"]["agent"] = [0.3, -4.0, 2.5]
    values, *_ = evaluate(tree, agent)
    expected = 2 * (F - m * c**2)  # string-limit trouser, free tip (P = 0): every agent alike
    assert np.abs(values["P"]).max() <= EXACT
    assert np.abs(values["G"] - expected).max() <= EXACT * 2 * F
    assert np.abs(values["E"]).max() <= EXACT * F * c  # legs with gamma = F - m c²: ideal


def test_dynamic_trouser_vanishes_at_the_legs_wave_speed():
    F, m = 2.0, 0.3
    values, *_ = evaluate(ex.dynamic_trouser(F=F, m=m, c=np.sqrt(F / m)))
    assert np.abs(values["G"]).max() <= EXACT * F


def test_dynamic_trouser_with_a_free_waist_carries_the_waist_momentum_flux():
    F, m, c = 2.0, 0.3, 1.5
    tree = ex.dynamic_trouser(F=F, m=m, c=c, free_waist=True)
    values, *_ = evaluate(tree, "arm:waist")
    # momentum: the waist (2m, at rest) feeds 2 m c x mass flux ... the tip must push with 2 m c² e_x
    F_ext = -values["P"]
    assert np.abs(F_ext - [2 * m * c**2, 0, 0]).max() <= EXACT
    assert np.abs(values["G"] - 2 * (F - m * c**2)).max() <= EXACT * F  # with the waist as agent
    tip_values, *_ = evaluate(tree, "tip")
    # an agent moving with the tip also does work against P: D = W - P·w = 2 c (F - m c²) + 2 m c³
    assert np.abs(tip_values["G"] - 2 * F).max() <= EXACT * F


# ---- A3: the peel (Kendall with inertia), and the string body as reference --------------------


@pytest.mark.parametrize("theta", [0.0, 0.3, np.pi / 2, 2.0, np.pi])
def test_peel_release_rate(theta):
    F, m, c = 2.0, 0.3, 1.5
    values, *_ = evaluate(ex.peel(F=F, m=m, c=c, theta=theta), "arm:strip")
    expected = (F - m * c**2) * (1 - np.cos(theta))
    assert np.abs(values["G"] - expected).max() <= EXACT * F
    tip_values, *_ = evaluate(ex.peel(F=F, m=m, c=c, theta=theta), "tip")
    assert np.abs(tip_values["D"] - F * c).max() <= EXACT * F * c  # docs/reference/spec.md §3: D = sigma c


def _peel_as_string(F, m, c, theta):
    """The same peel front as a string jump (docs/reference/spec.md §2.1): plus side the strip (s > s0), minus side
    the peeled arm, whose tangent X_s points towards the front."""
    tau = np.array([-np.cos(theta), np.sin(theta), 0.0])
    w = np.array([c, 0.0, 0.0])
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "string",
        "params": {"mu": m},
        "jump": {"s0_dot": [c], "agent": "plus"},
        "plus": {"X": [0, 0, 0], "X_s": [1.0, 0, 0], "X_t": [0, 0, 0], "sigma": 0.0},
        "minus": {"X": [0, 0, 0], "X_s": -tau, "X_t": w + c * tau, "sigma": F},
    }


def test_strands_match_the_string_body():
    """Two strands meeting at a point are a string's jump: the same P and W (E differs: the
    string's agent for E is the mean material velocity, the tip's the tip, A-6)."""
    F, m, c, theta = 2.0, 0.3, 1.5, 2.0
    values, *_ = evaluate(ex.peel(F=F, m=m, c=c, theta=theta), "arm:strip")
    report = jumpcheck.check(_peel_as_string(F, m, c, theta))
    supplies = report.cases[0].supplies
    np.testing.assert_allclose(values["P"][0], supplies["P"].mean, rtol=0, atol=EXACT)
    assert abs(values["W"][0] - supplies["W"].mean) <= EXACT
    assert abs(values["G"][0] - supplies["G"].mean) <= EXACT  # agent: the strip, in both


# ---- A4: a knife slitting a moving web, and the straight crack --------------------------------


def _knife_law(K, U):
    """P and W of the 1/r field sigma = (K/π) cos θ / r e_r e_r over a circle of radius r around
    the tip, the web moving at U e_x through it (n = e_r, ds = r dθ, V_n = -U cos θ), by sympy."""
    theta, r, K_, U_, mu = sp.symbols("theta r K U mu", positive=True)
    e_r = sp.Matrix([sp.cos(theta), sp.sin(theta)])
    g = K_ / sp.pi * sp.cos(theta)
    traction = (g / r) * e_r  # n·sigma = sigma_rr e_r on a circle
    V_n = -U_ * sp.cos(theta)
    flux = traction + mu * V_n * sp.Matrix([U_, 0])
    P = [sp.simplify(sp.integrate(q * r, (theta, 0, 2 * sp.pi))) for q in flux]
    power = traction.dot(sp.Matrix([U_, 0])) + sp.Rational(1, 2) * mu * V_n * U_**2
    W = sp.simplify(sp.integrate(power * r, (theta, 0, 2 * sp.pi)))
    assert not any(q.has(r) for q in [*P, W])  # the singularity cancels ds ∝ r: a finite limit
    subs = {K_: K, U_: U}
    return np.array([float(P[0].subs(subs)), float(P[1].subs(subs)), 0.0]), float(W.subs(subs))


def test_knife_release_rate_is_the_knife_force_through_a_genuine_contour_limit():
    K, U, gamma = 1.5, 2.0, 0.4
    P_law, W_law = _knife_law(K, U)
    values, _, state, _ = evaluate(ex.knife(K=K, U=U, gamma=gamma))
    assert np.abs(values["P"] - P_law).max() <= EXACT * K
    assert np.abs(values["W"] - W_law).max() <= EXACT * K * U
    assert np.abs(values["G"] - K).max() <= EXACT * K  # G = the knife force
    assert np.abs(values["J_e"] - K).max() <= EXACT * K
    assert np.abs(values["G_c"] - 2 * gamma).max() <= EXACT * K
    assert np.abs(values["E"] - U * (K - 2 * gamma)).max() <= EXACT * K * U
    # every radius (1e-3, 1e-2, 0.3) carries the same finite force: none of it is on the arms
    for c in range(3):
        P, W, _ = k.contour_fluxes(**state.contours.part(c), lam0_dot=state.lam0_dot)
        assert np.abs(P.value - P_law).max() <= EXACT * K
        assert np.abs(W.value - W_law).max() <= EXACT * K * U
    arms_only = ex.knife(K=K, U=U, gamma=gamma)
    arms_only["contours"] = {}
    assert np.abs(evaluate(arms_only)[0]["P"]).max() == 0.0
    _, _, statuses = case(ex.knife(K=K, U=U, gamma=gamma))
    assert statuses["tip_momentum"] == statuses["tip_energy"] == statuses["j_integral"] == "pass"
    assert statuses["contour_independence"] == statuses["free_faces"] == statuses["dissipation"] == "pass"


def test_limit_removes_contour_terms_that_grow_with_the_radius():
    """A bounded load on a face adds ``∫_0^2π p θ/2π sin θ dθ · eps = -p eps`` to P_y on a
    contour of radius eps: contour_independence sees it, the extrapolation to eps = 0 removes it."""
    K, U, p = 1.5, 2.0, 0.7
    theta = sp.symbols("theta")
    slope = float(sp.integrate(theta / (2 * sp.pi) * sp.sin(theta), (theta, 0, 2 * sp.pi)))
    assert slope == -1.0
    radii = (0.01, 0.02, 0.05)
    tree = ex.knife(K=K, U=U, face_load=p, radii=radii, points=24)
    values, _, state, _ = evaluate(tree)
    P_law, _ = _knife_law(K, U)
    for c, eps in enumerate(radii):
        P, _, _ = k.contour_fluxes(**state.contours.part(c), lam0_dot=state.lam0_dot)
        np.testing.assert_allclose(P.value[0], P_law + np.array([0, slope * p * eps, 0]), rtol=0, atol=EXACT)
    np.testing.assert_allclose(
        values["P"][0], P_law + np.array([0, slope * p * radii[0], 0]), rtol=0, atol=EXACT
    )
    np.testing.assert_allclose(values["P_limit"][0], P_law, rtol=0, atol=EXACT)
    _, _, statuses = case(tree)
    assert statuses["contour_independence"] == "fail"


def test_straight_crack_under_uniform_tension_has_no_supplies():
    values, *_ = evaluate(ex.straight_crack(tension=0.8, U=2.0))
    for name in ("P", "E", "W", "D", "A", "G", "G_c", "J_e", "BB", "M", "P_limit", "E_limit"):
        assert np.abs(values[name]).max() <= EXACT, name
    report, _, statuses = case(ex.straight_crack())
    assert report.exit_code == 0 and statuses["griffith"] == "pass"


# ---- A5: what must fail ------------------------------------------------------------------------


def test_knife_declared_free_and_ideal_fails():
    report, _, statuses = case(ex.knife_declared_free())
    assert report.exit_code == 1
    assert statuses["tip_momentum"] == statuses["tip_energy"] == statuses["griffith"] == "fail"
    assert statuses["tip_mass"] == statuses["free_faces"] == "pass"


def test_junction_that_creates_mass_fails_galilean_invariance_by_M_C():
    m, c = 0.3, 1.5
    tree = ex.junction_without_mass_conservation()
    M = (2.2 * m) * c - 2 * (m * c)  # waist 2.2 m fed at c, two legs of m leaving at c
    values, _, state, body = evaluate(tree)
    assert np.abs(values["M"] - M).max() <= EXACT
    report, c_, statuses = case(tree)
    assert report.exit_code == 1 and statuses["tip_mass"] == "fail"
    galilean = c_.invariance["galilean"]
    assert not galilean.passed and "tip_mass" in galilean.reason
    speed = np.linalg.norm([c, 0, 0] + c * np.array([0.0, np.cos(0.7), np.sin(0.7)]))  # largest |X_t|
    assert abs(galilean.max_change["P"] - abs(M) * speed) <= EXACT
    C = np.array([3.0, -1.0, 2.0])
    boosted = body.evaluate(boost(state, C, body.times(state))).supplies("tip")
    assert np.abs(boosted["P"].value - values["P"] - M * C).max() <= 1e-14


# ---- invariance ------------------------------------------------------------------------------

ANCHORS = {
    "trouser": ex.trouser,
    "dynamic_trouser": ex.dynamic_trouser,
    "free_waist": lambda: ex.dynamic_trouser(free_waist=True),
    "peel": ex.peel,
    "knife": ex.knife,
    "straight_crack": ex.straight_crack,
}


@pytest.mark.parametrize("name", list(ANCHORS))
@pytest.mark.parametrize("speed", [1.0, 1e2, 1e4])
def test_boosts_leave_G_E_A_J_unchanged(name, speed):
    tree = ANCHORS[name]()
    agent = tree["tip"].get("agent", "tip")
    values, sup, state, body = evaluate(tree, agent)
    rng = np.random.default_rng(7)
    C = speed * rng.standard_normal(3)
    b_sup = body.evaluate(boost(state, C, body.times(state))).supplies(agent)
    b_values = {q: v.value for q, v in b_sup.items()}
    b_values["G"] = b_values["A"] / b_values["adot"]
    eps = np.finfo(float).eps
    for q in ("E", "A", "D", "J_e", "P", "G_c", "E_limit"):
        scale = np.maximum(sup[q].scale, b_sup[q].scale)
        assert (
            np.abs(np.asarray(b_values[q] - values[q])).reshape(len(scale), -1).max(axis=1)
            <= 64 * eps * scale + 1e-300
        ).all(), q
    G_scale = b_sup["A"].scale / values["adot"]
    assert (np.abs(b_values["G"] - values["G"]) <= 64 * eps * G_scale).all()
    shift = b_values["W"] - values["W"] - values["P"] @ C  # W moves by exactly P·C
    assert (
        np.abs(shift) <= 64 * eps * (b_sup["W"].scale + np.linalg.norm(values["P"], axis=-1) * speed)
    ).all()
    assert np.abs(b_values["G"] - values["G"]).max() <= 1e-6 * max(1.0, np.abs(values["G"]).max())


@pytest.mark.parametrize("name", list(ANCHORS))
def test_rotation_turns_P_and_keeps_the_scalars(name):
    tree = ANCHORS[name]()
    agent = tree["tip"].get("agent", "tip")
    values, _, state, body = evaluate(tree, agent)
    Q = proper_rotation(11)
    turned = body.evaluate(rotate(state, Q)).supplies(agent)
    np.testing.assert_allclose(turned["P"].value, values["P"] @ Q.T, rtol=0, atol=1e-13)
    for q in ("E", "W", "D", "A", "G_c", "J_e", "BB", "M"):
        np.testing.assert_allclose(turned[q].value, values[q], rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("name", ["trouser", "knife", "peel", "dynamic_trouser"])
def test_linear_change_of_material_coordinates_changes_nothing(name):
    L = np.array([[1.3, 0.4], [-0.2, 0.9]])  # sheared and stretched
    tree = ANCHORS[name]()
    agent = tree["tip"].get("agent", "tip")
    values, *_ = evaluate(tree, agent)
    changed, *_ = evaluate(ex.change_coordinates(tree, L), agent)
    for q in ("P", "E", "W", "D", "A", "G", "G_c", "J_e", "BB", "M", "adot", "P_limit", "E_limit"):
        np.testing.assert_allclose(changed[q], values[q], rtol=1e-13, atol=1e-13, err_msg=q)


def test_every_anchor_passes_its_own_invariance_checks():
    for name, build in ANCHORS.items():
        _, c_, _ = case(build())
        assert c_.invariance["galilean"].passed and c_.invariance["rotation"].passed, name


# ---- kernels against explicit loops ------------------------------------------------------------


def test_contour_kernel_against_an_explicit_loop():
    rng = np.random.default_rng(3)
    N, K = 4, 7
    n = rng.standard_normal((N, K, 2))
    ds = rng.uniform(0.1, 1.0, (N, K))
    X_a = rng.standard_normal((N, K, 2, 3))
    X_t = rng.standard_normal((N, K, 3))
    sigma = rng.standard_normal((N, K, 2, 2))
    sigma = sigma + sigma.transpose(0, 1, 3, 2)
    mu = rng.uniform(0.5, 2.0, (N, K))
    lam0_dot = rng.standard_normal((N, 2))
    P, W, M = k.contour_fluxes(n=n, ds=ds, X_a=X_a, X_t=X_t, sigma=sigma, mu=mu, lam0_dot=lam0_dot)
    for i in range(N):
        P_i, W_i, M_i = np.zeros(3), 0.0, 0.0
        for j in range(K):
            V_n = lam0_dot[i] @ n[i, j]
            traction = sum(n[i, j, a] * sigma[i, j, a, b] * X_a[i, j, b] for a in range(2) for b in range(2))
            P_i += ds[i, j] * (traction + mu[i, j] * V_n * X_t[i, j])
            W_i += ds[i, j] * (traction @ X_t[i, j] + 0.5 * mu[i, j] * V_n * X_t[i, j] @ X_t[i, j])
            M_i += ds[i, j] * mu[i, j] * V_n
        np.testing.assert_allclose(P.value[i], P_i, rtol=1e-13, atol=1e-13)
        assert abs(W.value[i] - W_i) <= 1e-12 and abs(M.value[i] - M_i) <= 1e-13


def test_arm_kernels_against_an_explicit_loop():
    rng = np.random.default_rng(5)
    N, A = 3, 4
    f, m, gamma = rng.standard_normal((N, A)), rng.uniform(0, 1, (N, A)), rng.uniform(0, 1, (N, A))
    tau, X_t = rng.standard_normal((N, A, 3)), rng.standard_normal((N, A, 3))
    a = np.array([[[2.0, 0.3], [0.3, 1.0]]] * N)
    lam0_dot, t = rng.standard_normal((N, 2)), rng.standard_normal((N, A, 2))
    s = k.arm_rates(a=a, lam0_dot=lam0_dot, t=t)
    P, W, M = k.arm_fluxes(f=f, m=m, s=s, tau=tau, X_t=X_t)
    BB = k.boundary_boundary(gamma=gamma, s=s)
    for i in range(N):
        s_i = [lam0_dot[i] @ a[i] @ t[i, j] for j in range(A)]
        np.testing.assert_allclose(s[i], s_i, rtol=1e-14)
        P_i = sum(f[i, j] * tau[i, j] + m[i, j] * s_i[j] * X_t[i, j] for j in range(A))
        W_i = sum(
            f[i, j] * tau[i, j] @ X_t[i, j] + 0.5 * m[i, j] * s_i[j] * X_t[i, j] @ X_t[i, j] for j in range(A)
        )
        np.testing.assert_allclose(P.value[i], P_i, rtol=1e-13, atol=1e-14)
        assert abs(W.value[i] - W_i) <= 1e-13
        assert abs(M.value[i] - sum(m[i, j] * s_i[j] for j in range(A))) <= 1e-14
        assert abs(BB.value[i] - sum(gamma[i, j] * s_i[j] for j in range(A))) <= 1e-14


def test_boundary_boundary_term_of_a_straight_crack_is_minus_twice_gamma_adot():
    """``L_S ∂tλ0 (θ^R - θ^L)`` with ``L_S = -gamma``, ``θ^R = -θ^L = e`` (the crack's own
    direction, the paper's θ^R = -θ^L): ``-2 gamma adot``, the faces lengthening at adot each."""
    gamma, adot = 0.4, 2.0
    values, *_ = evaluate(ex.knife(gamma=gamma, U=adot))
    assert np.abs(values["BB"] + 2 * gamma * adot).max() <= EXACT


# ---- documents -----------------------------------------------------------------------------------


def test_npz_and_json_give_the_same_report(tmp_path):
    from jumpcheck.writers import write_tree

    tree = ex.knife()
    reports = []
    for suffix in ("json", "npz"):
        path = tmp_path / f"knife.{suffix}"
        write_tree(tree, path)
        report = jumpcheck.check(path)
        reports.append(json.dumps(report.to_dict()["cases"][0]["supplies"], sort_keys=True))
    assert reports[0] == reports[1]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda t: t["contours"]["r0"].update(ds=t["contours"]["r0"]["ds"][:-1]), "contours.r0.ds"),
        (lambda t: t["arms"]["upper_face"].pop("X_t"), "arms.upper_face.X_t"),
        (lambda t: t["tip"].update(agent="arm:nothing"), "tip.agent"),
        (lambda t: t["arms"]["upper_face"].update(role="crack"), "arms.upper_face.role"),
        (lambda t: t["contours"]["r1"]["sigma"].__setitem__((3, 0, 1), 5.0), "contours.r1.sigma"),
        (lambda t: t["contours"]["r1"].update(eps=[0.1, 0.2]), "contours.r1.eps"),
    ],
)
def test_bad_documents_name_the_field(change, field):
    from jumpcheck.errors import JumpcheckError

    tree = ex.knife()
    change(tree)
    with pytest.raises(JumpcheckError) as err:
        parse(tree)
    assert err.value.field is not None and err.value.field.startswith(field), err.value


def test_a_bad_file_exits_2_with_one_line(tmp_path):
    from click.testing import CliRunner

    from jumpcheck.cli import main
    from jumpcheck.writers import write_tree

    tree = ex.knife()
    tree["contours"]["r0"]["ds"] = tree["contours"]["r0"]["ds"][:-1]
    write_tree(tree, tmp_path / "bad.json")
    write_tree(ex.trouser(), tmp_path / "good.json")
    result = CliRunner().invoke(main, ["validate", str(tmp_path / "bad.json"), str(tmp_path / "good.json")])
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if "bad.json" in line]
    assert len(lines) == 1 and "contours.r0.ds" in lines[0] and "Traceback" not in result.output
    assert "good" in result.output


# ---- from fields: contours built at several radii -------------------------------------------


def _knife_mesh(K=1.5, U=2.0, gamma=0.4, mu=0.2, p=0.0, nr=40, nt=49):
    """The knife's exact field (``sigma = (K/π) cos θ / r e_r e_r``, plus ``p θ/2π`` on σ^22) on a
    polar mesh that moves with the tip, two frames."""
    return ex.knife_fields(K=K, U=U, gamma=gamma, mu=mu, face_load=p, rings=nr, rays=nt)


def test_from_fields_on_mesh_radii_reproduces_the_exact_field():
    from jumpcheck.extraction.tip import tip_from_fields

    K, U = 1.5, 2.0
    mesh = _knife_mesh(K=K, U=U)
    radii = mesh["fields"]["r"][[5, 15, 30]]  # on rings: the interpolation is exact there
    result = tip_from_fields(mesh, radii=radii)
    values, *_ = evaluate(result.tree)
    assert np.abs(values["G"] - K).max() <= EXACT * K
    assert np.abs(values["P"] - _knife_law(K, U)[0]).max() <= EXACT * K
    assert max(np.max(u) for u in result.info["uncertainty"].values()) <= EXACT * K * U
    report, _, statuses = case(result.tree)
    assert report.exit_code == 0 and statuses["contour_independence"] == "pass"


def test_from_fields_spread_over_radii_is_the_uncertainty():
    """Between the rings the interpolated 1/r field is off by little; a face load whose contour
    terms grow like eps (P_y = -p eps, derived above) sets the spread: p (eps_max - eps_min)/2."""
    from jumpcheck.extraction.tip import tip_from_fields

    K, U, p = 1.5, 2.0, 0.7
    radii = [0.011, 0.023, 0.047, 0.09]
    result = tip_from_fields(_knife_mesh(K=K, U=U, p=p, nt=97), radii=radii)
    P = np.array(result.info["values"]["P"])  # radii × frames × 3
    for i, eps in enumerate(radii):
        assert np.abs(P[i, :, 0] - K).max() <= 1e-3 * K
        assert np.abs(P[i, :, 1] + p * eps).max() <= 1e-3 * p * eps
    u = np.array(result.info["uncertainty"]["P"])
    assert np.abs(u[:, 1] - 0.5 * p * (radii[-1] - radii[0])).max() <= 1e-3 * p * radii[-1]
    limit = np.array(result.info["limit"]["P"])
    assert np.abs(limit[:, 1]).max() <= 1e-3 * p * radii[-1]  # the extrapolation to eps = 0
    G = np.array(result.info["values"]["G"])
    assert np.abs(G - K).max() <= 1e-3 * K
    assert result.tree["extraction"]["uncertainty"] == result.info["uncertainty"]


def test_from_fields_bad_mesh_names_the_field():
    from jumpcheck.errors import JumpcheckError
    from jumpcheck.extraction.tip import tip_from_fields

    mesh = _knife_mesh()
    mesh["fields"]["X_t"] = mesh["fields"]["X_t"][:, :-1]
    with pytest.raises(JumpcheckError) as err:
        tip_from_fields(mesh)
    assert err.value.field == "fields.X_t"
    with pytest.raises(JumpcheckError) as err:
        tip_from_fields(_knife_mesh(), radii=[1.0])
    assert err.value.field == "radii"


def test_extract_command_and_validate_read_a_tip_field_document(tmp_path):
    from click.testing import CliRunner

    from jumpcheck.cli import main
    from jumpcheck.documents import parse_with_pydantic
    from jumpcheck.writers import write_tree

    mesh = _knife_mesh()
    assert parse_with_pydantic(mesh).n_samples == parse(mesh).n_samples == 2
    write_tree(mesh, tmp_path / "mesh.npz")
    result = CliRunner().invoke(
        main, ["extract", str(tmp_path / "mesh.npz"), "-o", str(tmp_path / "tip.json")]
    )
    assert result.exit_code == 0, result.output
    tree = json.loads((tmp_path / "tip.json").read_text())
    assert tree["body"] == "sheet-tip" and len(tree["contours"]) == 4
    assert set(tree["extraction"]["uncertainty"]) >= {"P", "E", "G", "J_e"}
    report = jumpcheck.check(tmp_path / "mesh.npz")  # extracted on the fly
    G = report.cases[0].supplies["G"].mean
    assert abs(G - 1.5) <= 1e-3 * 1.5


def test_the_report_checks_a_change_of_material_coordinates_and_it_can_fail():
    from dataclasses import replace

    from jumpcheck.bodies.tip import SheetTip
    from jumpcheck.invariance import Coordinates
    from jumpcheck.tolerances import Tolerances

    _, c_, _ = case(ex.knife())
    assert c_.invariance["coordinates"].passed and c_.invariance["coordinates"].n_samples == 3

    class Careless(SheetTip):  # forgets that the stress is contravariant
        @classmethod
        def change_coordinates(cls, state, L):
            changed = SheetTip.change_coordinates(state, L)
            return replace(changed, contours=replace(changed.contours, sigma=state.contours.sigma))

    _, sup, state, _ = evaluate(ex.knife())
    check = Coordinates(Careless, Tolerances(()), agent="tip")
    check.add(state, sup, 0, 3)
    verdict = check.verdict()
    assert not verdict.passed and "P changes" in verdict.reason


@pytest.mark.parametrize("closed", [True, False])
def test_contours_given_by_their_points(closed):
    """Co-normals and weights formed from the points: exact where the rule is (a polygon's
    co-normals on a uniform circle are radial), the trapezoid on chords otherwise: the 1/r field's
    force then comes out as K times chord/arc, sin(h/2)/(h/2)."""
    K, U, points = 1.5, 2.0, 400
    tree = ex.knife(K=K, U=U, points=points)
    lam0 = np.asarray(tree["tip"]["lam0"])
    for c in tree["contours"].values():
        theta = np.arctan2(c["n"][:, 1], c["n"][:, 0])
        offsets = c["eps"] * np.stack([np.cos(theta), np.sin(theta)], -1)
        given_n = c.pop("n")
        c.pop("ds")
        if closed:  # the first and last points of the face-to-face circle coincide: drop one
            for key in ("X_a", "X_t", "sigma"):
                c[key] = c[key][:-1]
            offsets, given_n = offsets[:-1], given_n[:-1]
        c["lam"] = lam0[:, None, :] + offsets[None]
        c["closed"] = closed
    values, _, state, _ = evaluate(tree)
    h = 2 * np.pi / points
    if closed:
        np.testing.assert_allclose(state.contours.part(0)["n"][0], given_n, rtol=0, atol=1e-13)
        assert np.abs(values["P"][:, 0] - K * np.sin(h / 2) / (h / 2)).max() <= EXACT * K
    assert np.abs(values["G"] - K).max() <= 2e-5 * K


# ---- the command line's agent ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("agent", "law"),
    [
        ("arm:strip", lambda F, m, c, theta: (F - m * c**2) * (1 - np.cos(theta))),  # Kendall, inertia
        ("tip", lambda F, m, c, theta: F),  # D = F c: the tip's agent also works against P
        ("discontinuity", lambda F, m, c, theta: F),
    ],
)
def test_the_command_line_names_a_tips_agents(tmp_path, agent, law):
    from click.testing import CliRunner

    from jumpcheck.cli import main
    from jumpcheck.writers import write_tree

    F, m, c, theta = 2.0, 0.3, 1.5, 2.0
    tree = ex.peel(F=F, m=m, c=c, theta=theta)
    del tree["tip"]["agent"]  # the command line names it
    write_tree(tree, tmp_path / "peel.json")
    result = CliRunner().invoke(
        main, ["validate", str(tmp_path / "peel.json"), "--agent", agent, "--format", "json"]
    )
    assert result.exit_code in (0, 1), result.output
    (report,) = json.loads(result.stdout)["cases"]
    assert report["supplies"]["G"]["agent"] == report["supplies"]["A"]["agent"] == agent
    assert abs(report["supplies"]["G"]["mean"] - law(F, m, c, theta)) <= EXACT * F


def test_an_agent_the_body_does_not_have_is_one_line_naming_it(tmp_path):
    from click.testing import CliRunner

    from jumpcheck.cli import main
    from jumpcheck.writers import write_tree
    from tests.helpers import string_tree

    write_tree(ex.peel(), tmp_path / "peel.json")
    write_tree(string_tree(), tmp_path / "string.json")
    runner = CliRunner()
    for path, agent, words in (
        ("string.json", "tip", "not an agent of this body"),
        ("peel.json", "plus", "a sheet tip's agent is"),
        ("peel.json", "arm:nothing", "arm:strip"),
    ):
        result = runner.invoke(main, ["validate", str(tmp_path / path), "--agent", agent])
        lines = [line for line in result.stderr.splitlines() if path in line]
        assert result.exit_code == 2 and len(lines) == 1 and words in lines[0], result.output
        assert "agent" in lines[0] and "Traceback" not in result.output
    result = runner.invoke(main, ["validate", str(tmp_path / "peel.json"), "--agent", "tap"])
    assert result.exit_code == 2 and "did you mean 'tip'" in result.output


# ---- a kinked crack (docs/reference/tips.md A-9) ------------------------------------------------


@pytest.mark.parametrize("beta", [0.0, 0.3])
def test_a_crack_direction_off_the_tips_motion_is_a_warning(beta):
    """e turned by beta from the tip's motion: ``|lam0_dot - adot e| / adot = 2 sin(beta/2)``.
    The checks whose meaning depends on it say so: ``dissipation`` still passes, while
    ``D = adot J_e`` holds for J along the motion only, so ``j_integral`` (J along e) fails by
    ``adot (J_motion - J_e)`` and its reason says why."""
    tree = ex.knife()
    tree["tip"]["e"] = [-np.cos(beta), -np.sin(beta)]  # the tip runs along -x
    _, c_, statuses = case(tree)
    reasons = {v.id: v.reason or "" for v in c_.checks}
    assert statuses["dissipation"] == "pass"
    assert statuses["j_integral"] == ("fail" if beta else "pass")
    for check_id in ("j_integral", "dissipation"):
        assert ("kinked crack" in reasons[check_id]) == (beta > 0)
    if beta:
        assert f"{2 * np.sin(beta / 2):.3g}" in reasons["j_integral"]
        assert "3 of 3 samples" in reasons["j_integral"]


# ---- line arms: a fold's jump state approaching the tip ---------------------------------------


def test_the_trouser_folds_are_free_lines_at_every_point():
    """The semi-quiescent fold (sigma = mu c² across it on both sides, the waist at rest, the leg
    steady): P = 0 and E = 0 per length at every point, and every sheet check holds there."""
    values, _, state, _ = evaluate(ex.trouser())
    assert state.lines.names == ("upper_fold", "lower_fold") and state.lines.l.shape == (1, 8)
    assert np.abs(values["P_lines"]).max() <= EXACT and np.abs(values["E_lines"]).max() <= EXACT
    _, _, statuses = case(ex.trouser())
    assert statuses["lines"] == "pass"


def test_a_fold_that_carries_a_line_force_integrates_it_inside_the_smallest_contour():
    """A tension ``delta`` more on the upper leg's side of the upper fold: per length,
    ``P = [[nu_a sigma^ab X_b + mu V_n X_t]] = delta e_z`` and ``E = [[...]] - ½ P·(X_t+ + X_t-)
    = delta c - ½ delta c = ½ delta c`` (the leg: ν = -e_z, ν_1 = 1, V_n = c,
    X_t = (c, 0, c)); over ``l ∈ [0, eps = 0.01]`` the totals are ``delta eps e_z`` and
    ``½ delta c eps``, unchanged by a boost (the contours carry the same tension on the leg, and
    what they hold of it is subtracted: tests/bodies/test_bodies_tip_lines.py)."""
    delta, c, eps = 0.4, 0.05, 0.01
    tree = ex.trouser(c=c, fold_tension=delta)
    line = ex.trouser(c=c)["arms"]["upper_fold"]["line"]
    line["minus"]["sigma"][:, 0, 0] += delta
    np.testing.assert_array_equal(
        tree["arms"]["upper_fold"]["line"]["minus"]["sigma"], line["minus"]["sigma"]
    )
    values, _, state, body = evaluate(tree)
    np.testing.assert_allclose(values["P_lines"], [[0.0, 0.0, delta * eps]] * 3, rtol=0, atol=EXACT)
    np.testing.assert_allclose(values["E_lines"], 0.5 * delta * c * eps, rtol=0, atol=EXACT)
    boosted = body.evaluate(boost(state, np.array([1e4, -2e3, 3e3]), body.times(state))).supplies("tip")
    assert np.abs(boosted["P_lines"].value - values["P_lines"]).max() <= 1e-9
    assert np.abs(boosted["E_lines"].value - values["E_lines"]).max() <= 1e-9
    _, c_, statuses = case(tree)
    assert set(statuses.values()) == {"pass"} and c_.invariance["galilean"].passed


def test_a_line_whose_sides_part_fails_at_that_point():
    tree = ex.trouser()
    tree["arms"]["lower_fold"]["line"]["plus"]["X"] = tree["arms"]["lower_fold"]["line"]["plus"]["X"].copy()
    tree["arms"]["lower_fold"]["line"]["plus"]["X"][:, 2] += [0.0, 0.0, 1e-3]  # the third point
    report, c_, statuses = case(tree)
    assert report.exit_code == 1 and statuses["lines"] == "fail"
    assert abs(c_.check("lines").max_residual - 1e-3) <= EXACT


@pytest.mark.parametrize(
    ("edit", "where"),
    [
        (
            lambda t: t["arms"]["upper_inseam"].update(line=t["arms"]["upper_fold"]["line"]),
            "upper_inseam.line",
        ),
        (
            lambda t: t["arms"]["upper_fold"]["line"]["jump"].update(l=[0.01, 0.002, 0.05, 0.25]),
            "line.jump.l",
        ),
        (lambda t: t["arms"]["upper_fold"]["line"]["plus"].update(X_t=np.zeros((3, 3))), "line.plus.X_t"),
    ],
)
def test_a_bad_line_block_names_its_field(edit, where):
    from jumpcheck.errors import JumpcheckError

    tree = ex.trouser()
    edit(tree)
    with pytest.raises(JumpcheckError) as err:
        parse(tree)
    assert where in err.value.field
