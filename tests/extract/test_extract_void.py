"""Free and driven ends from fields: a field document's void side (docs/reference/spec.md §2.1,
§6.2; eqs. ``boundarymomentum``, ``boundaryenergy``).

Every record is generated here from an exact motion, and every expected number comes from the
law, not from the code:

- a tensionless straight string at rest or in uniform motion: nothing at its ends;
- the whirled whip: a straight string rotating rigidly at ω (in a tilted plane, drifting at V),
  ``μX_tt = ∂s(σX_s)`` gives ``σ = ½μω²(L² - s²)``: zero at the tip, where ``X_t = Lω e_θ + V``
  (a travelling wave cannot have σ → 0 at a curved end: σ = μc² all along it,
  tests/bodies/test_bodies_free_ends.py derives it);
- a chain sliding off a smooth table: ``μL ḧ = μgh``, the table part's tension ``μḧ d`` at
  distance d from its trailing end, zero there;
- a straight string pulled by a hand with force F: ``a = F/(μL)``, ``σ = F s/L``;
- elastica: a bent rod whirled rigidly, its rotating-frame shape integrated from the free tip
  (``F = 0``, ``X_ss = 0`` there) by the bulk equation ``bulkmomentumelastica``; with a couple
  ``Bκ_L`` at the tip instead, ``R = -Bκ_L n`` and ``E = -Bκ_L ω``.
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.errors import JumpcheckError
from jumpcheck.writers import write_tree

#: a tension (force) this small is zero at these records' scales (order 1): the free end's
#: terms all vanish there, so the relative tolerance has no scale and atol decides
ATOL = 1e-9


def _fields(body, s, t, X, sigma, *, params, X_t=None, atol=ATOL, **blocks):
    fields = {"s": s, "t": t, "X": X, "sigma": sigma}
    if X_t is not None:
        fields["X_t"] = X_t
    return {
        "jumpcheck": 1,
        "kind": "fields",
        "body": body,
        "params": params,
        "fields": fields,
        "tolerance": {"atol": atol},
        **blocks,
    }


def _rotation(axis, angle):
    """The rotation by ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _status(case):
    return {c.id: c.status for c in case.checks}


# --- at rest and in uniform motion ------------------------------------------------------------


@pytest.mark.parametrize("void", ["plus", "minus"])
@pytest.mark.parametrize("velocity", [(0.0, 0.0, 0.0), (3.0, -4.0, 12.0)])
@pytest.mark.parametrize("velocities", [True, False])
def test_free_end_at_rest_and_in_uniform_motion(void, velocity, velocities):
    """X = X0 + s e + V t, σ = 0: the end (the grid's last node for a void plus side, its first
    for a void minus side) is free, every supply is zero."""
    s, t = np.linspace(0.0, 1.0, 30), np.linspace(0.0, 1.0, 21)
    e, V = np.array([0.6, 0.0, 0.8]), np.asarray(velocity)
    X = np.array([1.0, 2.0, 3.0]) + s[None, :, None] * e + t[:, None, None] * V
    X_t = np.broadcast_to(V, X.shape).copy() if velocities else None
    tree = _fields("string", s, t, X, np.zeros((t.size, s.size)), params={"mu": 0.5}, X_t=X_t)
    tree[void] = {"void": True}
    extracted = jumpcheck.extract(tree).tree
    assert extracted[void] == {"void": True}
    material = extracted["minus" if void == "plus" else "plus"]
    end = s[-1] if void == "plus" else s[0]
    np.testing.assert_allclose(extracted["jump"]["s0"], end, atol=1e-15)
    np.testing.assert_allclose(
        material["X"], X[:, -1 if void == "plus" else 0][extracted["extraction"]["frame_index"]], atol=1e-12
    )
    np.testing.assert_allclose(material["X_t"], np.broadcast_to(V, material["X_t"].shape), atol=1e-9)
    assert "the end of the grid" in extracted["extraction"]["track"]["method"]
    case = jumpcheck.check(tree).cases[0]
    assert case.passed, [(c.id, c.reason) for c in case.checks if not c.passed]
    status = _status(case)
    assert status["momentum"] == status["energy"] == "pass"
    assert status["position"] == status["acceleration_compatibility"] == "n/a"
    assert "void" in case.check("acceleration_compatibility").reason
    assert case.check("momentum").equation == "boundarymomentum"
    assert case.declared["end"] == {"side": void, "kind": "free", "vanish": ["P", "W"]}
    for name in ("P", "W", "E"):
        assert np.abs(case.supplies[name].mean).max() <= 1e-12


# --- the whirled whip -------------------------------------------------------------------------

L, OMEGA, MU = 2.0, 3.0, 0.7
TILT = _rotation((1.0, 2.0, 0.5), 0.7)
DRIFT = np.array([0.5, -1.0, 0.25])


def _whip(s, t, L=L, omega=OMEGA, mu=MU):
    """X = Q(s e_r(ωt)) + V t, X_t = Q(sω e_θ) + V, σ = ½μω²(L² - s²)."""
    e_r = np.stack([np.cos(omega * t), np.sin(omega * t), 0 * t], axis=1) @ TILT.T
    e_th = np.stack([-np.sin(omega * t), np.cos(omega * t), 0 * t], axis=1) @ TILT.T
    X = s[None, :, None] * e_r[:, None, :] + t[:, None, None] * DRIFT
    X_t = omega * s[None, :, None] * e_th[:, None, :] + DRIFT
    sigma = np.broadcast_to(0.5 * mu * omega**2 * (L**2 - s**2), (t.size, s.size)).copy()
    return X, X_t, sigma, e_r, e_th


def test_the_whirled_whip_solves_the_bulk_equation():
    """``μX_tt = ∂s(σX_s)`` (eq. ``bulkmomentum``) for X = Q(s e_r(ωt)) + V t with
    σ = ½μω²(L² - s²), for any fixed rotation Q and drift V; σ(L) = 0."""
    sp = pytest.importorskip("sympy")
    s, t, w, mu, Ls = sp.symbols("s t omega mu L", positive=True)
    Q = sp.Matrix(TILT.tolist())
    X = Q * sp.Matrix([s * sp.cos(w * t), s * sp.sin(w * t), 0]) + sp.Matrix(DRIFT.tolist()) * t
    sigma = mu * w**2 * (Ls**2 - s**2) / 2
    residual = mu * X.diff(t, 2) - (sigma * X.diff(s)).diff(s)
    assert all(
        abs(float(sp.simplify(r).subs({s: 0.7, t: 0.3, w: 3, mu: 0.7, Ls: 2}))) < 1e-12 for r in residual
    )
    assert sigma.subs(s, Ls) == 0


def test_whip_tip_is_free():
    s, t = np.linspace(0.0, L, 50), np.linspace(0.0, 1.0, 31)
    X, _, sigma, e_r, e_th = _whip(s, t)
    tree = {**_fields("string", s, t, X, sigma, params={"mu": MU}), "plus": {"void": True}}
    extraction = jumpcheck.extract(tree)
    tip = extraction.tree["minus"]
    frames = np.asarray(extraction.tree["extraction"]["frame_index"])
    # the tip's limits, against the law: σ = 0, X_s = e_r, X_t = Lω e_θ + V (time-fitted)
    assert np.abs(tip["sigma"]).max() <= 1e-10
    np.testing.assert_allclose(tip["X_s"], e_r[frames], atol=1e-10)
    np.testing.assert_allclose(tip["X_t"], L * OMEGA * e_th[frames] + DRIFT, atol=5e-3)
    # each component within 2δ (δ is a standard uncertainty)
    assert np.all(np.abs(tip["X_t"] - (L * OMEGA * e_th[frames] + DRIFT)) <= 2 * tip["uncertainty"]["X_t"])
    case = jumpcheck.check(tree).cases[0]
    assert case.passed, [(c.id, c.reason) for c in case.checks if not c.passed]
    assert case.check("momentum").status == case.check("energy").status == "pass"
    assert np.abs(case.supplies["P"].mean).max() <= 1e-12


@pytest.mark.parametrize("tip", [0.0, 0.05])
def test_noisy_whip_tip_passes_free_and_fails_under_tension(tip):
    """Seeded noise of 0.1 % of the root tension on σ (and 10⁻⁵ L on X), judged at an atol of
    2 % of it. Adding a constant σ_tip to σ still solves the bulk equation (the whip is straight:
    (σX_s)' = σ'X_s), so σ_tip = 5 % is an exact whip held at its tip: called free it fails,
    its deviation several times its uncertainty; σ_tip = 0 passes. A third of a turn: the
    tip's force turns with the whip, and the verdict is on the record mean."""
    s, t = np.linspace(0.0, L, 60), np.linspace(0.0, 0.3, 41)
    X, _, sigma, _, _ = _whip(s, t)
    root = 0.5 * MU * OMEGA**2 * L**2
    rng = np.random.default_rng(5)
    noisy = sigma + tip * root + 1e-3 * root * rng.standard_normal(sigma.shape)
    X = X + 1e-5 * L * rng.standard_normal(X.shape)
    tree = {**_fields("string", s, t, X, noisy, params={"mu": MU}, atol=0.02 * root), "plus": {"void": True}}
    check = jumpcheck.check(tree).cases[0].check("momentum")
    if tip == 0.0:
        assert check.status == "pass"
        return
    assert check.status == "fail"
    assert check.measurement["deviation"] > 3 * check.measurement["u"]
    assert check.max_residual == pytest.approx(tip * root, rel=0.15)


def test_whip_tip_reversed_in_s_is_the_void_minus_side():
    """s → L - s: the tip is the first node, the material the plus side; the same verdict."""
    s, t = np.linspace(0.0, L, 50), np.linspace(0.0, 1.0, 31)
    X, X_t, sigma, _, _ = _whip(s, t)
    tree = _fields("string", s, t, X[:, ::-1], sigma[:, ::-1], params={"mu": MU}, X_t=X_t[:, ::-1])
    case = jumpcheck.check({**tree, "minus": {"void": True}}).cases[0]
    assert case.passed and case.declared["end"]["side"] == "minus"


def test_whip_cut_inside_is_not_free_and_the_track_ignores_what_lies_beyond():
    """The whip recorded on s ≤ L/2 only, called free: σ(L/2) = ⅜μω²L² acts at that end, and
    boundarymomentum fails by it. The full record with track.s0 = L/2 says the same: the nodes
    beyond s0 on the void side are ignored (here they are overwritten with anything at all).
    The record is a third of a turn: its verdicts judge the record mean of P, which a force
    turning with the whip averages away over whole turns."""
    s, t = np.linspace(0.0, L, 81), np.linspace(0.0, 0.3, 31)
    X, X_t, sigma, _, _ = _whip(s, t)
    half = s <= L / 2 + 1e-12
    expected = 0.375 * MU * OMEGA**2 * L**2
    cut = _fields("string", s[half], t, X[:, half], sigma[:, half], params={"mu": MU}, X_t=X_t[:, half])
    a = jumpcheck.check({**cut, "plus": {"void": True}}).cases[0]
    assert a.check("momentum").status == "fail"
    assert a.check("momentum").max_residual == pytest.approx(expected, rel=1e-9)
    rng = np.random.default_rng(7)
    junk = {k: v.copy() for k, v in (("X", X), ("X_t", X_t), ("sigma", sigma))}
    for v in junk.values():
        v[:, ~half] = rng.normal(size=v[:, ~half].shape) * 10
    full = _fields("string", s, t, junk["X"], junk["sigma"], params={"mu": MU}, X_t=junk["X_t"])
    tracked = {**full, "plus": {"void": True}, "track": {"s0": np.full(t.size, L / 2)}}
    extracted = jumpcheck.extract(tracked).tree
    assert "nodes beyond it on the void plus side ignored" in extracted["extraction"]["track"]["method"]
    b = jumpcheck.check(tracked).cases[0]
    assert b.check("momentum").status == "fail"
    assert b.check("momentum").max_residual == pytest.approx(expected, rel=1e-9)
    np.testing.assert_allclose(b.supplies["F_ext"].mean, a.supplies["F_ext"].mean, rtol=1e-9)


# --- a chain leaving a table edge -------------------------------------------------------------

G, LC, H0, MUC = 9.81, 1.5, 0.3, 0.4


def _table(n=121, m=31, t_end=0.35):
    """A chain of length LC sliding off a smooth table at x = 0 (the table along e_x, gravity
    -e_y), h hanging: μL ḧ = μgh, h = h0 cosh(kt), k = √(g/L). s from the trailing end (s = 0,
    on the table at x = h - L) to the hanging end. Table part (s < L - h): X = (h - L + s) e_x,
    X_t = ḣ e_x, σ = μḧ s (it accelerates with ḧ); hanging part: X = -(s - (L - h)) e_y,
    X_t = -ḣ e_y, σ = μ(g - ḧ)(L - s) (the part below accelerates with ḧ under gravity)."""
    k = np.sqrt(G / LC)
    s, t = np.linspace(0.0, LC, n), np.linspace(0.0, t_end, m)
    h, v, acc = H0 * np.cosh(k * t), H0 * k * np.sinh(k * t), H0 * k**2 * np.cosh(k * t)
    S, edge = s[None, :], (LC - h)[:, None]
    on_table = S < edge
    X = np.zeros((m, n, 3))
    X[..., 0] = np.where(on_table, S - edge, 0.0)
    X[..., 1] = np.where(on_table, 0.0, -(S - edge))
    X_t = np.zeros((m, n, 3))
    X_t[..., 0] = np.where(on_table, v[:, None], 0.0)
    X_t[..., 1] = np.where(on_table, 0.0, -v[:, None])
    sigma = np.where(on_table, MUC * acc[:, None] * S, MUC * (G - acc[:, None]) * (LC - S))
    return s, t, X, X_t, sigma, h, v, acc


def test_chain_end_leaving_a_table_edge_is_free():
    s, t, X, X_t, sigma, h, v, acc = _table()
    # the table part pulls on the hanging part at the edge with what gravity gives it
    edge = np.searchsorted(s, LC - h)
    assert np.allclose(MUC * acc * (LC - h), MUC * G * h * (LC - h) / LC)
    tree = {**_fields("string", s, t, X, sigma, params={"mu": MUC}, X_t=X_t), "minus": {"void": True}}
    extraction = jumpcheck.extract(tree)
    frames = np.asarray(extraction.tree["extraction"]["frame_index"])
    end = extraction.tree["plus"]
    np.testing.assert_allclose(end["X_t"], v[frames, None] * [1.0, 0.0, 0.0], atol=1e-9)
    assert np.abs(end["sigma"]).max() <= 1e-10
    assert (edge >= 40).all()  # the kink at the edge stays out of the end's windows
    case = jumpcheck.check(tree).cases[0]
    assert case.passed, [(c.id, c.reason) for c in case.checks if not c.passed]
    assert case.declared["end"] == {"side": "minus", "kind": "free", "vanish": ["P", "W"]}


def test_chain_cut_on_the_table_reports_the_pull_of_the_rest():
    """Only the chain beyond d = 0.2 (track.s0 = d, the minus side void: what lies before d is
    ignored): the part cut off would pull on it with μḧ d; called free it fails by that, and
    called driven the supply is F_ext = -μḧ d e_x (P = μḧ d e_x, the material on the plus
    side) in every frame, and W = μḧ d ḣ (E = W - P·X_t = 0: the 'hand' moves with the
    material). Energy is not judged free either (its record mean grows with ḣ: the verdict may
    be inconclusive, never a pass)."""
    d = 0.2
    s, t, X, X_t, sigma, _, v, acc = _table()
    tree = {
        **_fields("string", s, t, X, sigma, params={"mu": MUC}, X_t=X_t),
        "track": {"s0": np.full(t.size, d)},
    }
    free = jumpcheck.check({**tree, "minus": {"void": True}}).cases[0]
    assert free.check("momentum").status == "fail" and free.check("energy").status != "pass"
    assert free.check("momentum").max_residual == pytest.approx(MUC * acc.max() * d, rel=1e-6)
    driven = jumpcheck.check({**tree, "minus": {"void": True, "driven": True}}, per_sample=True).cases[0]
    assert driven.passed and driven.declared["end"]["kind"] == "driven"
    frames = np.asarray(jumpcheck.extract(tree | {"minus": {"void": True}}).tree["extraction"]["frame_index"])
    P = driven.supplies["P"].values
    np.testing.assert_allclose(P, MUC * acc[frames, None] * d * [1.0, 0.0, 0.0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(driven.supplies["W"].values, MUC * acc[frames] * d * v[frames], rtol=1e-6)
    assert np.abs(driven.supplies["E"].values).max() <= 1e-9


# --- a hand pulls the end ---------------------------------------------------------------------


def _pulled(F=2.0, Ls=1.2, mu=0.5, v0=0.3, n=60, m=41, noise=0.0, seed=3):
    """A straight string on a smooth plane pulled at s = Ls by a hand with force F along e: the
    whole string accelerates with a = F/(μLs), σ = F s/Ls; X = (s + v0 t + ½at²) e."""
    e = np.array([2.0, -1.0, 2.0]) / 3.0
    a = F / (mu * Ls)
    s, t = np.linspace(0.0, Ls, n), np.linspace(0.0, 1.0, m)
    X = (s[None, :] + v0 * t[:, None] + 0.5 * a * t[:, None] ** 2)[..., None] * e
    X_t = np.broadcast_to((v0 + a * t)[:, None, None] * e, X.shape).copy()
    sigma = np.broadcast_to(F * s / Ls, (m, n)).copy()
    rng = np.random.default_rng(seed)
    X = X + noise * Ls * rng.standard_normal(X.shape)
    X_t = X_t + noise * a * rng.standard_normal(X_t.shape)
    sigma = sigma + noise * F * rng.standard_normal(sigma.shape)
    return s, t, X, X_t, sigma, e, v0 + a * t, mu


def test_hand_force_is_recovered_within_its_uncertainty():
    """The hand's force F e is F_ext = -P at the driven end (the plus side void): P = -F e
    within the reported uncertainty; W = -F v (the hand's power F v goes into the string) and
    E = 0. Declared, the supplies pass; the same end called free fails by F."""
    F = 2.0
    s, t, X, X_t, sigma, e, v, mu = _pulled(F, noise=1e-4)
    tree = _fields("string", s, t, X, sigma, params={"mu": mu}, X_t=X_t, atol=1e-3)
    driven = {**tree, "plus": {"void": True, "driven": True}}
    assert jumpcheck.extract(driven).tree["plus"] == {"void": True, "driven": True}
    case = jumpcheck.check(driven).cases[0]
    assert case.declared["end"]["kind"] == "driven"
    P = case.supplies["P"]
    assert np.all(P.u > 0) and np.all(P.u < 0.01 * F)
    assert np.all(np.abs(P.mean + F * e) <= 2 * P.u)
    assert case.supplies["F_ext"].mean == pytest.approx((F * e).tolist(), abs=0.01 * F)
    W, E = case.supplies["W"], case.supplies["E"]
    assert (
        abs(
            W.mean
            + F
            * np.mean(
                v[
                    np.asarray(
                        jumpcheck.extract(tree | {"plus": {"void": True}}).tree["extraction"]["frame_index"]
                    )
                ]
            )
        )
        <= 2 * W.u
    )
    assert abs(E.mean) <= 2 * E.u
    declared = {
        **tree,
        "plus": {"void": True, "driven": True},
        "supplies": {"P": (-F * e).tolist(), "E": 0.0},
    }
    told = jumpcheck.check(declared).cases[0]
    assert told.check("momentum").status == "pass" and told.check("energy").status == "pass"
    free = jumpcheck.check({**tree, "plus": {"void": True}}).cases[0]
    assert free.check("momentum").status == "fail"
    assert free.check("momentum").max_residual == pytest.approx(F, rel=0.01)


# --- elastica ---------------------------------------------------------------------------------

B, M_ROT, MU_ROD, W_ROD, LR = 1.0, 0.01, 1.0, 2.0, 1.0


def _rod_shape(kappa_tip, theta_tip=0.7, n=81, substeps=8):
    """A planar elastica whirled rigidly at ω about the origin, X = R(ωt) Y(s). In the rotating
    frame the bulk equation (bulkmomentumelastica) is G' = -μω² Y with
    G = (σ - Mω²) Y' - B Y''' = (σ - Mω² + Bκ²) t - Bκ' n, so Y' = t(θ), θ' = κ,
    κ' = -G·n / B, σ = G·t + Mω² - Bκ²; integrated (RK4) from the tip s = L, where the force
    F = R G vanishes and the curvature is κ_tip (0: a free tip; else a couple Bκ_tip acts)."""

    def rate(y):
        x, yy, th, kap, gx, gy = y
        return np.array(
            [
                np.cos(th),
                np.sin(th),
                kap,
                (gx * np.sin(th) - gy * np.cos(th)) / B,
                -MU_ROD * W_ROD**2 * x,
                -MU_ROD * W_ROD**2 * yy,
            ]
        )

    h = -LR / (n - 1) / substeps
    y = np.array([LR, 0.0, theta_tip, kappa_tip, 0.0, 0.0])
    states = [y]
    for i in range((n - 1) * substeps):
        k1 = rate(y)
        k2 = rate(y + h / 2 * k1)
        k3 = rate(y + h / 2 * k2)
        k4 = rate(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if (i + 1) % substeps == 0:
            states.append(y)
    state = np.array(states[::-1])  # s = 0 … L
    tangent = np.stack([np.cos(state[:, 2]), np.sin(state[:, 2])], axis=1)
    sigma = np.sum(state[:, 4:6] * tangent, axis=1) + M_ROT * W_ROD**2 - B * state[:, 3] ** 2
    return np.linspace(0.0, LR, n), state, sigma


def _rod(kappa_tip, m=41, **blocks):
    s, state, sigma = _rod_shape(kappa_tip)
    t = np.linspace(0.0, 1.0, m)
    c, sn = np.cos(W_ROD * t)[:, None], np.sin(W_ROD * t)[:, None]
    Y = state[None, :, :2]
    X = np.zeros((m, s.size, 3))
    X[..., 0] = c * Y[..., 0] - sn * Y[..., 1]
    X[..., 1] = sn * Y[..., 0] + c * Y[..., 1]
    X_t = np.zeros_like(X)
    X_t[..., 0], X_t[..., 1] = -W_ROD * X[..., 1], W_ROD * X[..., 0]
    params = {"mu": MU_ROD, "M": M_ROT, "B": B}
    tree = _fields("elastica", s, t, X, np.tile(sigma, (m, 1)), params=params, X_t=X_t, atol=2e-3)
    return {**tree, **blocks}, state


def test_the_rotating_frame_force_of_the_whirled_rod():
    """For X = R(ωt) Y(s), Y' = T(θ) = (cos θ, sin θ, 0), the contact force of
    bulkmomentumelastica, ``F = M X_tts - B X_sss + σ X_s``, is ``R G`` with
    ``G = (σ - Mω² + Bθ'²) T - Bθ'' N`` (N = (-sin θ, cos θ, 0)), and μX_tt = -μω² R Y: the bulk
    equation μX_tt = ∂s F is ``G' = -μω² Y``, the ODE :func:`_rod_shape` integrates (with
    ``κ = θ'``, ``κ' = -G·N/B`` and ``σ = G·T + Mω² - Bκ²``)."""
    sp = pytest.importorskip("sympy")
    s, t, w, M, Bs = sp.symbols("s t omega M B", positive=True)
    theta, sigma = sp.Function("theta")(s), sp.Function("sigma")(s)
    R = sp.Matrix([[sp.cos(w * t), -sp.sin(w * t), 0], [sp.sin(w * t), sp.cos(w * t), 0], [0, 0, 1]])
    T = sp.Matrix([sp.cos(theta), sp.sin(theta), 0])
    N = sp.Matrix([-sp.sin(theta), sp.cos(theta), 0])
    X_s = R * T  # the tangent of X = R Y
    F = M * X_s.diff(t, 2) - Bs * X_s.diff(s, 2) + sigma * X_s
    kappa = theta.diff(s)
    G = (sigma - M * w**2 + Bs * kappa**2) * T - Bs * kappa.diff(s) * N
    assert sp.simplify(R.T * F - G) == sp.zeros(3, 1)
    Y = sp.Matrix([sp.Function("Y1")(s), sp.Function("Y2")(s), 0])
    assert sp.simplify((R * Y).diff(t, 2) + w**2 * R * Y) == sp.zeros(3, 1)


def test_elastica_free_tip_of_a_whirled_bent_rod():
    """The rod bends (|κ| up to 1.4 at the root), its free tip has F = 0 and B X_ss = 0: the
    free end passes (P, R, W within 2e-3 of the rod's O(1) forces, the scale of its fits)."""
    tree, state = _rod(0.0, plus={"void": True})
    assert np.abs(state[:, 3]).max() > 1.0
    # the integration keeps the rod inextensible and the tip as set: |Y'| = 1 by construction,
    # F = 0 and κ = 0 at s = L, and the root's force is what the bulk equation leaves there
    assert state[-1, 3] == 0.0 and np.all(state[-1, 4:] == 0.0)
    case = jumpcheck.check(tree).cases[0]
    assert case.passed, [(c.id, c.reason) for c in case.checks if not c.passed]
    assert case.declared["end"]["vanish"] == ["P", "R", "W"]
    for name in ("P", "R"):
        assert np.all(np.abs(case.supplies[name].mean) <= 2 * case.supplies[name].u + 1e-6)


def test_elastica_tip_with_a_couple_fails_when_free_and_reports_it_when_driven():
    """κ_tip = ½: the couple B κ_tip acts at the tip. Called free, torque (R = 0) and energy
    fail; called driven, |R| = Bκ_tip in every frame (R = -B X_ss⁻ = -Bκ_tip n, turning with
    the rod) and E = W = -Bκ_tip ω (X_ss·X_ts = κ_tip ω: the couple's power on the rod), P = 0."""
    kappa = 0.5
    free = jumpcheck.check(_rod(kappa, plus={"void": True})[0]).cases[0]
    assert free.check("torque").status == "fail" and free.check("energy").status == "fail"
    tree = _rod(kappa, plus={"void": True, "driven": True})[0]
    case = jumpcheck.check(tree, per_sample=True).cases[0]
    assert case.passed
    R = case.supplies["R"].values
    np.testing.assert_allclose(np.linalg.norm(R, axis=1), B * kappa, rtol=0.02)
    E = case.supplies["E"]
    assert abs(E.mean + B * kappa * W_ROD) <= 2 * E.u + 1e-6
    assert abs(E.mean + B * kappa * W_ROD) <= 1e-3
    assert np.abs(case.supplies["P"].mean).max() <= 2e-3


# --- what a void side may not be --------------------------------------------------------------


def _base():
    s, t = np.linspace(0.0, 1.0, 12), np.linspace(0.0, 1.0, 9)
    X = s[None, :, None] * np.array([1.0, 0.0, 0.0]) + 0 * t[:, None, None]
    return _fields("string", s, t, X, np.zeros((t.size, s.size)), params={"mu": 1.0})


@pytest.mark.parametrize(
    ("blocks", "field", "words"),
    [
        ({"plus": {"void": True}, "minus": {"void": True}}, "minus.void", "at most one side"),
        (
            {"plus": {"void": True, "reservoir": True}, "track": {"s0": [1.0] * 9}},
            "plus.reservoir",
            "not both",
        ),
        (
            {"plus": {"void": True}, "minus": {"reservoir": True}, "track": {"s0": [1.0] * 9}},
            "minus.reservoir",
            "material",
        ),
        ({"minus": {"driven": True}}, "minus.driven", "only a void side"),
        ({"plus": {"void": True}, "track": {"s0": [0.0] * 9}}, "track.s0", "no node of the material"),
        ({"minus": {"void": True}, "track": {"s0": [0.5] * 8 + [1.0]}}, "track.s0", "frame 8"),
    ],
)
def test_bad_void_sides_are_named(blocks, field, words):
    with pytest.raises(JumpcheckError, match=words) as info:
        jumpcheck.extract({**_base(), **blocks})
    assert info.value.location == field


def test_bad_void_side_exits_2_with_one_line(tmp_path):
    path = tmp_path / "two-voids.npz"
    write_tree({**_base(), "plus": {"void": True}, "minus": {"void": True}}, path)
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert lines == [f"{path}: minus.void: at most one side may be void (the other is the material)"]


def test_a_model_field_document_has_void_sides_too():
    """A model's field document may end in a free end as the built-in bodies' do. Cut through
    the stretched lariat at the grid's last node and called free, the end carries the loop's
    tension (jumpcheck.exact.fields.ExtensibleLariat): the extensible string's momentum flux is
    sigma X_s / lambda with |X_s| = lambda, so momentum fails by sigma there. With the sample's
    track the "end" runs through the material at the flow's speed, where sigma X_s / lambda +
    mu s0_dot X_t = 0 (the lariat's balance): momentum passes, and mass fails (the material
    vanishes into the void)."""
    from jumpcheck.exact.fields import ExtensibleLariat, sample

    tree = sample(ExtensibleLariat(), 40, frames=9)
    fixed = {k: v for k, v in tree.items() if k != "track"}
    result = jumpcheck.extract({**fixed, "plus": {"void": True}})
    assert result.tree["plus"] == {"void": True} and result.tree["model"] == tree["model"]
    np.testing.assert_array_equal(result.tree["jump"]["s0_dot"], 0.0)
    momentum = jumpcheck.check(result.tree).cases[0].check("momentum")
    assert momentum.status == "fail"
    sigma = np.asarray(tree["fields"]["sigma"])[:, -1]
    np.testing.assert_allclose(momentum.max_residual, np.max(sigma), rtol=1e-3)
    running = jumpcheck.check(jumpcheck.extract({**tree, "plus": {"void": True}}).tree).cases[0]
    assert running.check("momentum").status == "pass" and running.check("mass").status == "fail"


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_the_extracted_jump_document_checks_as_the_fields_do(tmp_path, suffix):
    """``jumpcheck extract`` writes the void side into the jump document; read back from either
    container, it gives the field document's verdicts and supplies."""
    s, t = np.linspace(0.0, L, 40), np.linspace(0.0, 1.0, 31)
    X, _, sigma, _, _ = _whip(s, t)
    fields = tmp_path / "whip.npz"
    write_tree({**_fields("string", s, t, X, sigma, params={"mu": MU}), "plus": {"void": True}}, fields)
    jumps = tmp_path / f"jumps{suffix}"
    result = CliRunner().invoke(main, ["extract", str(fields), "-o", str(jumps)])
    assert result.exit_code == 0, result.output
    a, b = (jumpcheck.check(p).cases[0] for p in (fields, jumps))
    assert _status(a) == _status(b) and b.passed
    assert b.declared["end"] == {"side": "plus", "kind": "free", "vanish": ["P", "W"]}
    np.testing.assert_allclose(a.supplies["P"].mean, b.supplies["P"].mean, rtol=0, atol=1e-15)


def test_the_frame_diagnosis_names_the_void_side(tmp_path):
    """``diagnose`` (and the frame plot it draws) says which side is void, not 'a reservoir'."""
    from jumpcheck.documents import parse
    from jumpcheck.extraction import diagnose

    s, t = np.linspace(0.0, L, 40), np.linspace(0.0, 1.0, 31)
    X, _, sigma, _, _ = _whip(s, t)
    tree = {**_fields("string", s, t, X, sigma, params={"mu": MU}), "plus": {"void": True, "driven": True}}
    frame = diagnose(parse(tree), None, 15)
    assert frame["unfitted"] == {"plus": "void (a driven end: no material)"} and set(frame["sides"]) == {
        "minus"
    }
