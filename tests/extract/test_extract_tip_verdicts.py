"""Verdicts on a sheet tip extracted from fields (docs/reference/spec.md §9): the spread of the supplies
over the contours' radii is their uncertainty, declared supplies are judged by the equivalence
rule on a Galilean-invariant scale, and boosts of the fields do not change the verdict.

The field is the knife's exact 1/r field (a web moving at U past a knife of force K, faces of
energy gamma: P = K e_x, E = U (K - 2 gamma), docs/reference/tips.md anchor A4), with seeded noise on
the stress and the velocity at every node of the polar mesh, over many frames."""

from __future__ import annotations

import numpy as np
import pytest

import jumpcheck
from jumpcheck.bodies import for_document
from jumpcheck.documents import parse
from jumpcheck.exact import tip as ex
from jumpcheck.extraction.tip import tip_from_fields

K, U, GAMMA, MU = 1.5, 2.0, 0.4, 0.2
SUPPLIES = ("tip_momentum", "tip_energy")


def noisy_knife(frames=32, noise=0.01, seed=0, C=(0.0, 0.0, 0.0)):
    """The knife's field document over ``frames`` frames, the stress perturbed by ``noise`` times
    its local size ``K / (π r)`` and the velocity by ``noise`` U (seeded), seen in a frame
    moving with ``-C`` (every velocity + C, every position + C t)."""
    mesh = ex.knife_fields(K=K, U=U, gamma=GAMMA, mu=MU)
    f = mesh["fields"]
    rng = np.random.default_rng(seed)
    t = 0.05 * np.arange(frames)
    C = np.asarray(C, dtype=float)

    def frames_of(a):
        return np.broadcast_to(a[:1], (frames, *a.shape[1:])).copy()

    sigma = frames_of(f["sigma"])
    wobble = rng.standard_normal(sigma.shape)
    sigma += (
        noise * (K / np.pi / f["r"])[None, :, None, None, None] * 0.5 * (wobble + np.swapaxes(wobble, -1, -2))
    )
    X_t = frames_of(f["X_t"])
    X_t[..., :2] += noise * U * rng.standard_normal((*X_t.shape[:-1], 2))
    f.update(t=t, sigma=sigma, X_t=X_t + C, X_a=frames_of(f["X_a"]))
    mesh["track"] = {
        "lam0": np.stack([-U * t, 0 * t], -1),
        "lam0_dot": np.tile([-U, 0.0], (frames, 1)),
        "X": t[:, None] * C,
        "w": np.tile(C, (frames, 1)),
    }
    for arm in mesh["arms"].values():
        arm["X_t"] = np.asarray(arm["X_t"], dtype=float) + C
    return mesh


def declared(mesh, factor=1.0, **radii):
    """The extracted tip with the knife's supplies declared (``factor`` times the true ones)."""
    tree = tip_from_fields(mesh, **radii).tree
    tree["supplies"] = {"P": [factor * K, 0.0, 0.0], "E": factor * U * (K - 2 * GAMMA)}
    return tree


def verdicts(tree, **options):
    report = jumpcheck.check(tree, **options)
    assert not report.errors, report.errors
    (case,) = report.cases
    return {v.id: v for v in case.checks}, case


def test_the_physical_scales_are_the_invariant_terms_of_the_knife():
    """On the exact knife: ``scale_P = Σ ds Σ_ab |n_a||sigma^ab||X_b| + Σ ds |mu V_n| |v|``, with
    ``v = X_t - w = U e_x`` (an explicit loop over the contour's points here), and
    ``scale_E = Σ ds [traction size · |v| + ½ |mu V_n| |v|²] + 2 gamma U``; neither changes under a
    boost, while the terms' own sizes grow with it."""
    tree = ex.knife(K=K, U=U, gamma=GAMMA, mu=MU)
    c = tree["contours"]["r0"]  # the smallest
    P_size = D_size = 0.0
    for n, ds, X_a, sigma in zip(c["n"], c["ds"], c["X_a"], c["sigma"], strict=True):
        traction = sum(
            abs(n[a]) * abs(sigma[a, b]) * np.linalg.norm(X_a[b]) for a in range(2) for b in range(2)
        )
        flow = abs(MU * (-U) * n[0])
        P_size += ds * (traction + flow * U)
        D_size += ds * (traction * U + 0.5 * flow * U * U)
    for C in ([0.0, 0, 0], [1e4, -3e3, 2e3]):
        boosted = ex.knife(K=K, U=U, gamma=GAMMA, mu=MU)
        for part in [*boosted["contours"].values(), *boosted["arms"].values()]:
            part["X_t"] = np.asarray(part["X_t"], dtype=float) + C
        boosted["tip"]["w"] = np.asarray(C, dtype=float)
        boosted["tip"]["X"] = boosted["tip"]["t"][:, None] * np.asarray(C)
        doc = parse(boosted)
        body = for_document(doc)
        ev = body.evaluate(body.state(doc))
        scales = ev.scales("tip")
        np.testing.assert_allclose(scales["P"], P_size, rtol=1e-12)
        np.testing.assert_allclose(scales["E"], D_size + 2 * GAMMA * U, rtol=1e-12)
        np.testing.assert_allclose(scales["A"], D_size, rtol=1e-12)  # the tip's agent: A = D
        if C[0]:
            assert (ev.supplies("tip")["P"].scale > 5 * P_size).all()  # the terms' sizes grow


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("noise", [0.01, 0.15])
def test_noisy_field_never_fails_its_true_supplies_and_fails_them_half_off(noise, seed):
    mesh = noisy_knife(noise=noise, seed=seed)
    true, _ = verdicts(declared(mesh))
    for check_id in SUPPLIES:
        v = true[check_id]
        assert v.status.value in ("pass", "inconclusive"), (check_id, v.reason)
        assert v.measurement["u_sys_parts"]["delta"] > 0  # the spread over the radii entered
    if noise == 0.01:  # resolved: the equivalence test passes
        assert {true[c].status.value for c in SUPPLIES} == {"pass"}
    off, _ = verdicts(declared(mesh, factor=1.5))
    for check_id in SUPPLIES:
        assert off[check_id].status.value == "fail", (check_id, off[check_id].reason)


def test_the_spread_is_the_uncertainty_of_the_record():
    """δ of each frame is half the range of P over the radii (the extraction's own figure), and
    the record's u_sys is its weighted mean, not divided by the number of frames."""
    mesh = noisy_knife(noise=0.05, seed=3)
    extraction = tip_from_fields(mesh)
    spread = np.linalg.norm(np.asarray(extraction.info["uncertainty"]["P"]), axis=-1)
    checks, _ = verdicts(declared(mesh))
    delta = checks["tip_momentum"].measurement["u_sys_parts"]["delta"]
    assert spread.min() <= delta <= spread.max()
    assert delta >= 0.5 * np.median(spread)


def test_an_exact_field_has_no_spread_and_passes():
    mesh = noisy_knife(noise=0.0)
    radii = {"radii": mesh["fields"]["r"][[5, 12, 20, 30]]}  # on rings: no interpolation error
    checks, _ = verdicts(declared(mesh, **radii))
    for check_id in SUPPLIES:
        assert checks[check_id].status.value == "pass"
        assert checks[check_id].measurement["u_sys"] <= 1e-12 * K * U


@pytest.mark.parametrize("factor", [1.0, 1.5])
def test_galilean_boosts_to_1e4_leave_the_verdict_unchanged(factor):
    base, _ = verdicts(declared(noisy_knife(noise=0.05, seed=4), factor))
    for C in ([1e4, 0, 0], [0, -1e4, 0], [3e3, 4e3, 5e3]):
        boosted, case = verdicts(declared(noisy_knife(noise=0.05, seed=4, C=C), factor))
        assert {k: v.status for k, v in boosted.items()} == {k: v.status for k, v in base.items()}
        for check_id in SUPPLIES:
            a, b = base[check_id].measurement, boosted[check_id].measurement
            for key in ("deviation", "u", "scale", "tau"):
                assert abs(a[key] - b[key]) <= 1e-6 * max(1.0, abs(a[key])), (check_id, key, C)
        assert abs(case.supplies["G"].mean - K) <= 0.05 * K


def test_griffith_and_the_j_integral_do_not_depend_on_the_frame():
    """The knife declared ideal fails griffith (E = U(K - 2 gamma) = 1.4, not 0) at rest and in
    frames moving at 10⁴, where the terms' sizes (|P||w|) would otherwise swallow it;
    ``D = adot J_e`` holds in every frame."""
    for C in ([0.0, 0, 0], [1e4, 0, 0], [0, 3e3, -4e3]):
        mesh = noisy_knife(noise=0.01, seed=5, C=C)
        mesh["tip"]["ideal"] = True
        checks, _ = verdicts(tip_from_fields(mesh).tree)
        assert checks["griffith"].status.value == "fail", C
        assert checks["j_integral"].status.value == "pass", C
        assert checks["tip_velocity_compatibility"].status.value == "pass", C
        G_minus_Gc = U * (K - 2 * GAMMA) / U
        scale = checks["griffith"].max_residual / checks["griffith"].max_scaled_residual
        assert abs(checks["griffith"].max_residual - G_minus_Gc) <= 0.05 * G_minus_Gc
        assert scale < 5 * K  # the invariant scale, (scale_D + 2 gamma U) / U, not |P| |w| / U
