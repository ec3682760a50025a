"""Free and driven ends: a void side (docs/reference/spec.md §2.1, eqs. ``boundarymomentum``, ``boundaryenergy``,
``boundarymomentumsurf``, ``boundaryenergysurf``).

Every expected number is derived here from the bulk equations and the one-sided balances of the
paper, not read from the code: the momentum and energy that enter a piece of string through an
end that moves at ``s0_dot`` are ``σX_s + μ s0_dot X_t`` and ``σX_s·X_t + ½μ s0_dot X_t·X_t``
(the Leibniz rule on ``∫^{s0(t)} μX_t ds`` and ``∫^{s0(t)} ½μX_t·X_t ds`` with the bulk equation
``μX_tt = ∂s(σX_s)``, verified symbolically below); at a free end both vanish.
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.errors import JumpcheckError

TOL = 1e-12


def _doc(body, material, *, void="plus", s0_dot=0.0, params=None, extra=None, **jump):
    other = "minus" if void == "plus" else "plus"
    n = len(np.atleast_1d(s0_dot))
    tree = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": body,
        "params": params or {"mu": 1.0},
        "jump": {"s0_dot": np.broadcast_to(np.asarray(s0_dot, dtype=float), (n,)).tolist(), **jump},
        void: {"void": True, **(extra or {})},
        other: material,
    }
    return tree


def _case(tree, **options):
    return jumpcheck.check(tree, **options).cases[0]


def _status(case):
    return {c.id: c.status for c in case.checks}


# --- the one-sided balances, derived ----------------------------------------------------------


def test_end_fluxes_are_the_leibniz_rule_of_the_bulk_equation():
    """d/dt of the momentum and kinetic energy of ``∫_a^{s0(t)}``, for a string that solves its
    bulk equation (a lariat, σ = μc², in a frame where it also drifts), is the flux through s0
    minus that through a: ``[σX_s + μ s0_dot X_t]`` and ``[σX_s·X_t + ½μ s0_dot X_t·X_t]``
    (the constraint does no work: X_s·X_ts = 0)."""
    sp = pytest.importorskip("sympy")
    s, t, a, c, mu, q, V, w = sp.symbols("s t a c mu q V w", real=True)
    s0 = q * t + w * t**2  # an end that moves and accelerates through the material
    u = s + c * t
    X = sp.Matrix([sp.cos(u), sp.sin(u), 0]) + sp.Matrix([V, 0, 0]) * t
    sigma = mu * c**2
    X_t, X_s = X.diff(t), X.diff(s)
    assert sp.simplify(mu * X.diff(t, 2) - (sigma * X_s).diff(s)) == sp.zeros(3, 1)
    momentum = sp.integrate(mu * X_t, (s, a, s0)).diff(t)
    energy = sp.integrate(mu * X_t.dot(X_t) / 2, (s, a, s0)).diff(t)
    flux_p = (sigma * X_s + mu * s0.diff(t) * X_t).subs(s, s0) - (sigma * X_s).subs(s, a)
    flux_e = (sigma * X_s.dot(X_t) + mu * s0.diff(t) * X_t.dot(X_t) / 2).subs(s, s0) - (
        sigma * X_s.dot(X_t)
    ).subs(s, a)
    assert sp.simplify(momentum - flux_p) == sp.zeros(3, 1)
    assert sp.simplify(energy - flux_e) == 0


# --- string anchors ---------------------------------------------------------------------------


@pytest.mark.parametrize("void", ["plus", "minus"])
@pytest.mark.parametrize("velocity", [(0.0, 0.0, 0.0), (3.0, -4.0, 12.0)])
def test_free_end_at_rest_and_in_uniform_motion_gives_zero(void, velocity):
    """A tensionless straight string at rest or in uniform motion: nothing enters its end."""
    material = {"X": [2.0, 1.0, 0.0], "X_s": [0.6, 0.8, 0.0], "X_t": list(velocity), "sigma": 0.0}
    case = _case(_doc("string", material, void=void))
    assert case.passed
    status = _status(case)
    assert status["momentum"] == status["energy"] == "pass"
    assert status["position"] == status["velocity_compatibility"] == "n/a"
    assert "void" in case.check("position").reason
    for name in ("P", "E", "W", "D", "A"):
        assert np.abs(case.supplies[name].max).max() <= TOL
    assert case.check("momentum").equation == "boundarymomentum"
    assert case.check("energy").equation == "boundaryenergy"
    assert case.declared["end"] == {"side": void, "kind": "free", "vanish": ["P", "W"]}
    assert case.invariance["galilean"].passed and case.invariance["rotation"].passed


def test_a_travelling_wave_has_tension_mu_c2_everywhere():
    """Why the whip's tip is taken from a whirled whip: in a travelling wave X = F(s - ct) + Vt of
    an inextensible string (any curved F), the bulk equation μc²F'' = σ'F' + σF'' forces
    σ' = 0 and σ = μc² (F'' ⟂ F'), so a tip with σ = 0 in a travelling wave is straight and in
    uniform motion (test_free_end_at_rest_and_in_uniform_motion_gives_zero); a tip whose
    tension vanishes while the string curves needs a motion that is not a travelling wave."""
    sp = pytest.importorskip("sympy")
    s, t, c, mu, kappa = sp.symbols("s t c mu kappa", positive=True)
    sigma = sp.Function("sigma")
    u = s - c * t
    F = sp.Matrix([sp.cos(kappa * u), sp.sin(kappa * u), 0]) / kappa  # a circle by arc length
    X = F + sp.Matrix([1, 2, 3]) * t
    residual = mu * X.diff(t, 2) - (sigma(u) * X.diff(s)).diff(s)
    tangent, normal = X.diff(s), X.diff(s, 2) / kappa
    along = sp.simplify(residual.dot(tangent))
    across = sp.simplify(residual.dot(normal))
    assert sp.simplify(along + sp.Subs(sp.Derivative(sigma(s), s), s, u).doit()) == 0
    assert sp.solve(across, sigma(u)) == [mu * c**2]


def _rotating_whip(L=2.0, omega=3.0, mu=0.7, drift=(0.5, -1.0, 0.25), n=9):
    """A straight string rotating about s = 0 at rate ω (and drifting uniformly): X = s e_r(ωt) +
    V t. Bulk: μX_tt = -μω² s e_r = ∂s(σ e_r) gives σ = ½μω²(L² - s²), zero at the free tip
    s = L, where X_t = Lω e_θ + V: the whip's tip, which the tension whirls round."""
    t = np.linspace(0.0, 2.0, n)
    e_r = np.stack([np.cos(omega * t), np.sin(omega * t), 0 * t], axis=1)
    e_th = np.stack([-np.sin(omega * t), np.cos(omega * t), 0 * t], axis=1)
    V = np.asarray(drift)
    sigma = 0.5 * mu * omega**2 * (L**2 - L**2)
    return (
        t,
        {
            "X": (L * e_r + t[:, None] * V).tolist(),
            "X_s": e_r.tolist(),
            "X_t": (L * omega * e_th + V).tolist(),
            "sigma": np.full(n, sigma).tolist(),
        },
        mu,
    )


def test_whip_tip_is_free():
    t, tip, mu = _rotating_whip()
    case = _case(_doc("string", tip, void="plus", s0_dot=np.zeros(t.size), params={"mu": mu}, t=t.tolist()))
    assert case.passed, [(c.id, c.reason) for c in case.checks]
    assert np.abs(case.supplies["P"].max).max() <= TOL and abs(case.supplies["W"].max) <= TOL


def test_the_same_string_cut_inside_is_not_free():
    """Cut the rotating string at s = L/2 and call that a free end: the tension ½μω²(L² - L²/4)
    acts there. boundarymomentum fails by σ = ⅜μω²L², and the supply is F_ext = -P."""
    L, omega, mu = 2.0, 3.0, 0.7
    sigma = 0.5 * mu * omega**2 * (L**2 - (L / 2) ** 2)
    end = {"X": [L / 2, 0, 0], "X_s": [1.0, 0, 0], "X_t": [0, L / 2 * omega, 0], "sigma": sigma}
    case = _case(_doc("string", end, void="plus", params={"mu": mu}))
    assert not case.passed
    assert case.check("momentum").status == "fail"
    assert case.check("momentum").max_residual == pytest.approx(0.375 * mu * omega**2 * L**2, rel=1e-14)
    # minus side material, plus void: P = 0 - σX_s, so the cut-off outer part pulled outward
    assert case.supplies["F_ext"].mean == pytest.approx([sigma, 0, 0], abs=TOL)
    # the tension's power σX_s·X_t is zero here (X_t ⟂ X_s): only momentum fails
    assert case.check("energy").status == "pass"


def _table_chain(L=1.5, h0=0.3, g=9.81, mu=0.4, n=12):
    """A chain of length L sliding off a smooth table, h hanging: μL ḧ = μ g h, so h = h0 cosh(kt),
    k = √(g/L). Its trailing end on the table (s grows towards the edge at x = 0, X_s = e_x: the
    chain is the plus side, nothing lies on the minus side) is free: the tension at distance d
    from it is μ ḧ d (the table part accelerates with ḧ), zero at the end. Samples up to the
    moment the end leaves the edge (h = L)."""
    k = np.sqrt(g / L)
    t_leave = np.arccosh(L / h0) / k
    t = np.linspace(0.0, t_leave, n)
    h, v, acc = h0 * np.cosh(k * t), h0 * k * np.sinh(k * t), h0 * k**2 * np.cosh(k * t)
    x_end = -(L - h)  # the trailing end, on the table at x < 0
    e_x = np.array([1.0, 0.0, 0.0])
    return t, dict(L=L, h=h, v=v, acc=acc, mu=mu, x_end=x_end, e_x=e_x)


def test_chain_end_leaving_a_table_edge():
    """The trailing end of a chain sliding off a table is free at every moment, the last one (it
    reaches the edge at speed √(g(L² - h0²)/L)) included. The material is on the plus side of the
    end (s grows towards the edge), so the minus side is void."""
    t, c = _table_chain()
    n = t.size
    end = {
        "X": (c["x_end"][:, None] * c["e_x"]).tolist(),
        "X_s": np.tile(c["e_x"], (n, 1)).tolist(),
        "X_t": (c["v"][:, None] * c["e_x"]).tolist(),
        "sigma": np.zeros(n).tolist(),
    }
    case = _case(_doc("string", end, void="minus", s0_dot=np.zeros(n), params={"mu": c["mu"]}, t=t.tolist()))
    assert case.passed
    g, L, h0 = 9.81, c["L"], c["h"][0]
    assert c["v"][-1] == pytest.approx(np.sqrt(g * (L**2 - h0**2) / L), rel=1e-13)
    # the table part's tension at the edge, μ ḧ (L - h): the end there is not free
    edge = {**end, "sigma": (c["mu"] * c["acc"] * (L - c["h"])).tolist()}
    bad = _case(_doc("string", edge, void="minus", s0_dot=np.zeros(n), params={"mu": c["mu"]}, t=t.tolist()))
    assert bad.check("momentum").status == "fail"
    worst = np.max(c["mu"] * c["acc"] * (L - c["h"]))
    assert bad.check("momentum").max_residual == pytest.approx(worst, rel=1e-13)
    # the tension's power on the moving end is σ v: boundaryenergy fails as well
    assert bad.check("energy").max_residual == pytest.approx(
        np.max(c["mu"] * c["acc"] * (L - c["h"]) * c["v"]), rel=1e-13
    )


def test_driven_end_reports_the_hand_force():
    """A hand holds the end of a string under tension σ and moves with it: the supply is the
    hand's force, F_ext = σX_s⁻ (outward along the tangent, with the minus side the string), and
    the hand, moving with the end's material, absorbs nothing: E = A = 0 (a material end's
    boundaryenergy is redundant with boundarymomentum). Galilean invariance holds."""
    sigma, X_s, X_t = 5.0, np.array([0.0, 0.6, 0.8]), np.array([1.0, 2.0, -1.0])
    end = {"X": [0, 0, 0], "X_s": X_s.tolist(), "X_t": X_t.tolist(), "sigma": sigma}
    tree = _doc("string", end, void="plus", extra={"driven": True})
    case = _case(tree)
    assert case.passed
    assert case.check("momentum").status == "n/a"  # nothing declared: the supply is reported
    assert case.supplies["F_ext"].mean == pytest.approx((sigma * X_s).tolist(), abs=TOL)
    assert case.supplies["W"].mean == pytest.approx(-sigma * X_s @ X_t, abs=TOL)
    assert abs(case.supplies["E"].mean) <= TOL and abs(case.supplies["A"].mean) <= TOL
    assert case.declared["end"]["kind"] == "driven"
    assert case.invariance["galilean"].passed
    declared = _case({**tree, "supplies": {"P": (-sigma * X_s).tolist(), "E": 0.0}})
    assert declared.check("momentum").status == "pass" and declared.check("energy").status == "pass"
    # a declaration at an end not marked driven is a driven end with a known supply
    known = _case({**_doc("string", end, void="plus"), "supplies": {"P": (-sigma * X_s).tolist()}})
    assert known.check("momentum").status == "pass"
    assert known.check("energy").status == "fail"  # W = 0 is still implied: σX_s·X_t ≠ 0


def test_an_end_that_swallows_material_breaks_mass_and_galilean_invariance():
    """A lariat (σ = μc², X_t = cX_s) flowing into a point fixed in space (s0_dot = -c, the
    minus side the string): boundarymomentum holds, σX_s + μ s0_dot X_t = (μc² - μc²)X_s = 0,
    but boundaryenergy does not, σc + ½μ(-c)c² = ½μc³ (W = -½μc³ with the minus side the
    material); the flux μc leaves into nothing (mass fails) and P changes by μc C under a
    boost. Such a sink is a reservoir, not a void."""
    mu, c = 0.8, 2.5
    X_s = np.array([0.0, 0.0, 1.0])
    end = {"X": [0, 0, 0], "X_s": X_s.tolist(), "X_t": (c * X_s).tolist(), "sigma": mu * c**2}
    case = _case(_doc("string", end, void="plus", s0_dot=-c, params={"mu": mu}))
    assert case.check("momentum").status == "pass"
    assert case.check("energy").status == "fail"
    assert case.supplies["W"].mean == pytest.approx(-0.5 * mu * c**3, rel=1e-14)
    assert case.check("mass").status == "fail"
    assert case.check("mass").max_residual == pytest.approx(mu * c, rel=1e-14)
    galilean = case.invariance["galilean"]
    assert not galilean.passed and "mass" in galilean.reason
    # the boost of speed |C| = c (the case's velocity scale) moves P by μ c |C|
    assert galilean.max_change["P"] == pytest.approx(mu * c * c, rel=1e-12)


@pytest.mark.parametrize(
    ("tree", "field"),
    [
        ({"plus": {"void": True}, "minus": {"void": True}}, "minus.void"),
        ({"plus": {"void": True, "X": [0, 0, 0]}}, "plus.X"),
        ({"plus": {"void": True, "reservoir": True}}, "plus.reservoir"),
        (
            {"minus": {"X": [0, 0, 0], "X_s": [1, 0, 0], "X_t": [0, 0, 0], "sigma": 0, "driven": True}},
            "minus.driven",
        ),
        ({"plus": {"void": True}, "jump": {"s0_dot": [0.0], "agent": "plus"}}, "jump.agent"),
    ],
)
def test_bad_void_sides_are_named(tree, field):
    base = _doc("string", {"X": [0, 0, 0], "X_s": [1, 0, 0], "X_t": [0, 0, 0], "sigma": 0.0}, void="plus")
    with pytest.raises(JumpcheckError) as info:
        jumpcheck.check({**base, **tree})
    assert info.value.location.endswith(field) or field in str(info.value)


# --- elastica ---------------------------------------------------------------------------------


def _rotating_rod(L=1.2, omega=2.0, mu=0.9, M=0.05, B=0.3, tip_tension=None):
    """A straight elastica rotating about s = 0: X = s e_r, X_ss = X_sss = 0, X_ts = ω e_θ,
    X_tts = -ω² e_r. Bulk (bulkmomentumelastica): -μω² s e_r = ∂s((σ - Mω²) e_r), so
    σ = ½μω²(L² - s²) + σ(L); the free tip needs F = M X_tts + σ X_s = 0, i.e. σ(L) = Mω²
    (the rotary inertia's share of the contact force), and B X_ss + M s0_dot X_ts = 0 holds."""
    sigma = M * omega**2 if tip_tension is None else tip_tension
    tip = {
        "X": [L, 0, 0],
        "X_s": [1, 0, 0],
        "X_ss": [0, 0, 0],
        "X_sss": [0, 0, 0],
        "X_t": [0, L * omega, 0],
        "X_ts": [0, omega, 0],
        "X_tts": [-(omega**2), 0, 0],
        "sigma": sigma,
    }
    return _doc("elastica", tip, void="plus", params={"mu": mu, "M": M, "B": B})


def test_elastica_free_tip_of_a_rotating_rod():
    case = _case(_rotating_rod())
    assert case.passed, [(c.id, c.reason) for c in case.checks]
    assert case.declared["end"]["vanish"] == ["P", "R", "W"]
    for name in ("P", "R"):
        assert np.abs(case.supplies[name].max).max() <= TOL


def test_elastica_tip_without_the_rotary_share_is_not_free():
    M, omega = 0.05, 2.0
    case = _case(_rotating_rod(tip_tension=0.0))
    assert case.check("momentum").status == "fail"
    assert case.check("momentum").max_residual == pytest.approx(M * omega**2, rel=1e-14)
    assert case.check("torque").status == "pass"


def test_elastica_clamped_by_a_hand_reports_moment_and_force():
    """A hand clamps the end of a bent rod at rest (the minus side; curvature κ, X_sss = -κ² X_s
    on a circular arc): the supplies are the one-sided brackets with their sign, R = -B X_ss⁻ and
    P = B X_sss⁻ (the hand's couple and force are -R and -P)."""
    B, kappa = 0.3, 1.7
    tip = {
        "X": [0, 0, 0],
        "X_s": [1, 0, 0],
        "X_ss": [0, kappa, 0],
        "X_sss": [-(kappa**2), 0, 0],
        "X_t": [0, 0, 0],
        "X_ts": [0, 0, 0],
        "X_tts": [0, 0, 0],
        "sigma": 0.0,
    }
    case = _case(
        _doc("elastica", tip, void="plus", extra={"driven": True}, params={"mu": 1.0, "M": 0.0, "B": B})
    )
    assert case.passed
    assert case.supplies["R"].mean == pytest.approx([0, -B * kappa, 0], abs=TOL)
    assert case.supplies["P"].mean == pytest.approx([-B * kappa**2, 0, 0], abs=TOL)


# --- sheet ------------------------------------------------------------------------------------


def _sheet_edge(X_t, sigma, *, lam0_dot=(0.0, 0.0), void="plus", mu=1.0):
    """A flat sheet X = λ¹ e_x + λ² e_y with its edge along λ¹ = 0 (l = λ²: θ = e_y, N = e_z,
    ν = θ × N = e_x, the plus side λ¹ > 0)."""
    material = {
        "X": [0, 0, 0],
        "X_a": [[1, 0, 0], [0, 1, 0]],
        "X_t": list(X_t),
        "sigma": [[sigma[0], sigma[1]], [sigma[1], sigma[2]]],
    }
    other = "minus" if void == "plus" else "plus"
    return {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": mu},
        "jump": {"lam0_dot": [list(lam0_dot)], "lam0_l": [[0.0, 1.0]]},
        void: {"void": True},
        other: material,
    }


@pytest.mark.parametrize("void", ["plus", "minus"])
def test_sheet_free_edge_in_uniform_motion(void):
    case = _case(_sheet_edge((1.0, -2.0, 0.5), (0.0, 0.0, 3.0), void=void))
    # σ^{22} acts along the edge: ν_a σ^{ab} X_b = σ^{11} e_x + σ^{12} e_y = 0 (boundarymomentumsurf)
    assert case.passed, [(c.id, c.reason) for c in case.checks]
    assert case.check("momentum").equation == "boundarymomentumsurf"
    assert case.check("energy").equation == "boundaryenergysurf"
    assert case.check("curve_tangent").status == "n/a"


def test_sheet_edge_under_normal_stress_is_not_free():
    """σ^{11} = 2, σ^{12} = 0.5 on the edge λ¹ = 0 of the minus side: the traction
    ν_a σ^{ab} X_b = (2, 0.5, 0) per length (P = -(it) with the plus side void), and the power
    on X_t = (1, 1, 0) is 2.5."""
    case = _case(_sheet_edge((1.0, 1.0, 0.0), (2.0, 0.5, 0.0)))
    assert case.check("momentum").status == "fail" and case.check("energy").status == "fail"
    assert case.supplies["P"].mean == pytest.approx([-2.0, -0.5, 0.0], abs=TOL)
    assert case.supplies["W"].mean == pytest.approx(-2.5, abs=TOL)


def test_sheet_edge_is_the_string_end_per_length():
    """A sheet of parallel strings (X = string(λ¹) + λ² e_z), cut along a line λ¹ = const moving
    at lam0_dot: per unit length of the edge, P and W are the string's at its end."""
    mu, c, sigma = 0.6, 1.5, 2.0
    X_s = np.array([0.6, 0.8, 0.0])
    X_t = np.array([0.3, -0.1, 0.7])
    sheet = {
        "jumpcheck": 1,
        "kind": "jump",
        "body": "sheet",
        "params": {"mu": mu},
        "jump": {"lam0_dot": [[-c, 0.0]], "lam0_l": [[0.0, 1.0]]},
        "plus": {"void": True},
        "minus": {
            "X": [0, 0, 0],
            "X_a": [X_s.tolist(), [0, 0, 1]],
            "X_t": X_t.tolist(),
            "sigma": [[sigma, 0], [0, 0]],
        },
    }
    string = _doc(
        "string",
        {"X": [0, 0, 0], "X_s": X_s.tolist(), "X_t": X_t.tolist(), "sigma": sigma},
        void="plus",
        s0_dot=-c,
        params={"mu": mu},
    )
    a, b = _case(sheet), _case(string)
    # the sheet's ν = θ × N with θ = e_z, N = X_1 × X_2 / |…|: ν = X_s here, so V_n = lam0_dot^1
    assert a.supplies["P"].mean == pytest.approx(b.supplies["P"].mean, abs=TOL)
    assert a.supplies["W"].mean == pytest.approx(b.supplies["W"].mean, abs=TOL)
    assert a.supplies["E"].mean == pytest.approx(b.supplies["E"].mean, abs=TOL)


def test_sheet_free_edge_sample_a_hem_in_general_coordinates():
    """The shipped free edge: a frame that is nowhere orthonormal, a tension τ along the edge
    (σ^ab = τ lam0_l^a lam0_l^b, which a free edge may carry: ν_a lam0_l^a = ν·X_l = 0), a
    flapping velocity: P = 0 and W = 0 at every sample, boosted or rotated."""
    from jumpcheck.exact import get
    from jumpcheck.kernels import sheet as ks

    tree = get("sheet-free-edge").build()
    a = ks.metric(tree["minus"]["X_a"])
    assert np.abs(a - np.eye(2)).max() > 0.1
    case = _case(tree)
    assert case.passed and case.declared["end"]["kind"] == "free"
    assert case.check("momentum").max_residual < 1e-14  # stresses and frames of order 1
    # the same edge under an added isotropic stress (a traction across the edge) is not free
    nu_up = tree["minus"]["sigma"] + 0.3 * np.eye(2)
    assert not _case({**tree, "minus": {**tree["minus"], "sigma": nu_up}}).passed


def test_the_agent_cannot_be_the_void_side():
    tree = _doc("string", {"X": [0, 0, 0], "X_s": [1, 0, 0], "X_t": [0, 1, 0], "sigma": 0.0}, void="plus")
    with pytest.raises(JumpcheckError, match="void"):
        jumpcheck.check(tree, agent="plus")
    assert _case(tree, agent="minus").passed  # the end's own material: A = W - P·X_t = 0
