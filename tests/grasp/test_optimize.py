from __future__ import annotations

import math

import numpy as np
import pytest
from _grasp_helpers import sphere_contacts, spread_contacts

from handsdvi.errors import DataError, HandsDviWarning
from handsdvi.grasp import (
    CONE_TOL,
    Contact,
    cone_violation,
    grasp_matrix,
    internal_force_basis,
    optimize_grasp_forces,
    particular_solution,
    pyramid_edges,
)

METHODS = ("socp", "qp", "lp")


def _check(cs, G, w, r, normal_min=0.0, normal_max=None):  # type: ignore[no-untyped-def]
    lam = r.components
    assert np.linalg.norm(G @ lam + w) <= 1e-6
    viol = cone_violation(cs, lam, normal_min, normal_max)
    assert np.all(viol <= CONE_TOL * max(1.0, np.linalg.norm(lam)))
    assert r.cost == pytest.approx(np.linalg.norm(lam))
    off = 0
    for i, c in enumerate(cs):
        assert np.allclose(r.contact_forces[i], lam[off : off + 3])
        off += c.dims


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["pcwf", "soft", "complete"])
def test_every_solution_satisfies_equilibrium_and_the_cones(
    method: str, kind: str, rng: np.random.Generator
) -> None:
    solved = 0
    for trial in range(12):
        nc = int(rng.integers(3, 7))
        cs = sphere_contacts(rng, nc, mu=float(rng.uniform(0.3, 1.0)), type_=kind)
        G = grasp_matrix(cs, (0.1, 0.0, 0.05))
        N = internal_force_basis(G)
        w = rng.normal(size=6) * np.array([1, 1, 1, 0.03, 0.03, 0.03])
        f_p, _ = particular_solution(G, np.eye(G.shape[1]), w)
        nmin = 0.05 if trial % 2 else 0.0
        nmax = 50.0 if trial % 3 == 0 else None
        r = optimize_grasp_forces(
            cs,
            G,
            w,
            N,
            f_p,
            normal_min=nmin,
            normal_max=nmax,
            method=method,  # type: ignore[arg-type]
        )
        if r.force_closure:
            solved += 1
            _check(cs, G, w, r, nmin, nmax)
            assert r.status == "solved" and r.controllable_dim == N.shape[1]
            if kind != "complete":
                assert np.all(r.normal_forces(cs) >= nmin - 1e-9)
        else:
            assert math.isinf(r.cost) and np.isnan(r.contact_forces).all()
    assert solved >= 4


def test_the_three_methods_agree_on_feasibility_and_order_their_costs(
    rng: np.random.Generator,
) -> None:
    for _ in range(8):
        cs = sphere_contacts(rng, 5, mu=0.6)
        G = grasp_matrix(cs, (0.1, 0.0, 0.05))
        N = internal_force_basis(G)
        w = rng.normal(size=6) * np.array([1, 1, 1, 0.02, 0.02, 0.02])
        f_p, _ = particular_solution(G, np.eye(15), w)
        rs = {
            m: optimize_grasp_forces(cs, G, w, N, f_p, normal_min=0.1, method=m, pyramid_sides=16)
            for m in METHODS
        }  # type: ignore[arg-type]
        if rs["qp"].force_closure:  # pyramids are inside the cones
            assert rs["socp"].force_closure
            assert rs["qp"].cost >= rs["socp"].cost - 1e-6
            assert rs["lp"].force_closure
            assert rs["lp"].cost >= rs["qp"].cost - 1e-6  # the QP minimises the 2-norm


@pytest.mark.parametrize("mu", [0.3, 0.5, 1.0])
@pytest.mark.parametrize("fmin", [0.0, 2.0])
def test_two_finger_disc_grasp_matches_the_closed_form(mu: float, fmin: float) -> None:
    """A disc of radius r squeezed along x by two fingers, weight m g along -y.

    Equilibrium gives equal normal forces N, tangential forces m g / 2 each; friction needs
    N >= m g / (2 mu); the 2-norm sqrt(2 (N^2 + (m g / 2)^2)) is smallest at the smallest N.
    """
    r, mg = 0.03, 2.0
    cs = [
        Contact("index", 3, [r, 0, 0], [-1, 0, 0], mu=mu),
        Contact("thumb", 3, [-r, 0, 0], [1, 0, 0], mu=mu),
    ]
    G = grasp_matrix(cs, np.zeros(3))
    w = np.array([0.0, -mg, 0.0, 0.0, 0.0, 0.0])
    N = internal_force_basis(G)
    assert N.shape == (6, 1)  # the squeeze
    f_p, _ = particular_solution(G, np.eye(6), w)
    Nn = max(fmin, mg / (2 * mu))
    expected = math.sqrt(2 * (Nn**2 + (mg / 2) ** 2))
    res = optimize_grasp_forces(cs, G, w, N, f_p, normal_min=fmin, method="socp")
    assert res.force_closure
    assert res.cost == pytest.approx(expected, rel=1e-6)
    assert np.allclose(res.contact_forces, [[-Nn, mg / 2, 0], [Nn, mg / 2, 0]], atol=1e-5)
    # an 8-sided inscribed pyramid has its apothem, mu cos(pi/8), along the contact's t1 or
    # between two faces; bounding the cost between the exact and the apothem solutions
    for m in ("qp", "lp"):
        rp = optimize_grasp_forces(cs, G, w, N, f_p, normal_min=fmin, method=m, pyramid_sides=8)  # type: ignore[arg-type]
        assert rp.force_closure
        Nin = max(fmin, mg / (2 * mu * math.cos(math.pi / 8)))
        assert expected - 1e-6 <= rp.cost <= math.sqrt(2 * (Nin**2 + (mg / 2) ** 2)) + 1e-6


def test_too_little_friction_is_not_force_closure_with_the_internal_forces_fixed() -> None:
    cs = [
        Contact("index", 3, [0.03, 0, 0], [-1, 0, 0], mu=0.3),
        Contact("thumb", 3, [-0.03, 0, 0], [1, 0, 0], mu=0.3),
    ]
    G = grasp_matrix(cs, np.zeros(3))
    w = np.array([0.0, -2.0, 0.0, 0.0, 0.0, 0.0])
    f_p, _ = particular_solution(G, np.eye(6), w)
    for m in METHODS:
        # no controllable internal force (E empty): the particular solution alone slips
        r = optimize_grasp_forces(cs, G, w, np.zeros((6, 0)), f_p, method=m)  # type: ignore[arg-type]
        assert not r.force_closure and r.status == "infeasible"
        # a squeeze bounded at 2 N is not enough (needs 3.33 N)
        r = optimize_grasp_forces(cs, G, w, internal_force_basis(G), f_p, normal_max=2.0, method=m)  # type: ignore[arg-type]
        assert not r.force_closure


def test_a_wrench_outside_the_range_of_g_cannot_be_balanced() -> None:
    cs = [
        Contact("index", 3, [0.03, 0, 0], [-1, 0, 0]),
        Contact("thumb", 3, [-0.03, 0, 0], [1, 0, 0]),
    ]
    G = grasp_matrix(cs, np.zeros(3))
    w = np.array([0.0, 0.0, 0.0, 0.1, 0.0, 0.0])  # torque about the line of the fingers
    f_p, res = particular_solution(G, np.eye(6), w)
    assert res > 0.05
    r = optimize_grasp_forces(cs, G, w, internal_force_basis(G), f_p)
    assert not r.force_closure and r.status == "unbalanceable"


def test_preload_is_added_to_the_particular_solution() -> None:
    cs = spread_contacts(4)
    G = grasp_matrix(cs, np.zeros(3))
    N = internal_force_basis(G)
    w = np.zeros(6)
    squeeze = np.concatenate([c.normal for c in cs])
    pre = N @ (N.T @ squeeze)  # the internal part of a uniform squeeze
    r = optimize_grasp_forces(
        cs, G, w, np.zeros((12, 0)), np.zeros(12), preload=pre, normal_min=0.01
    )
    assert r.force_closure and r.cost == pytest.approx(np.linalg.norm(pre))


def test_optimize_validates_its_inputs() -> None:
    cs = spread_contacts(3)
    G = grasp_matrix(cs, np.zeros(3))
    N = internal_force_basis(G)
    z = np.zeros(9)
    with pytest.raises(DataError, match="expected G"):
        optimize_grasp_forces(cs, G, np.zeros(6), N, np.zeros(8))
    with pytest.raises(DataError, match="method"):
        optimize_grasp_forces(cs, G, np.zeros(6), N, z, method="simplex")  # type: ignore[arg-type]
    with pytest.raises(DataError, match="normal_min"):
        optimize_grasp_forces(cs, G, np.zeros(6), N, z, normal_min=-1.0)
    with pytest.raises(DataError, match="normal_max"):
        optimize_grasp_forces(cs, G, np.zeros(6), N, z, normal_min=1.0, normal_max=0.5)
    with pytest.raises(DataError, match="pyramid_sides"):
        pyramid_edges(2)


def test_pyramid_faces() -> None:
    D, c = pyramid_edges(4)
    assert D.shape == (4, 2) and c == pytest.approx(math.sqrt(0.5))
    assert np.allclose(np.linalg.norm(D, axis=1), 1.0)


def test_rank_deficient_grasp_warns_in_the_analysis() -> None:
    from handsdvi.grasp import Grasp, analyze_grasp
    from handsdvi.kinematics import ParadigmaticHand

    hand = ParadigmaticHand()
    q = np.full(20, 0.5)
    F = hand.segment_frames(q)
    a, b = F["index"][3, :3, 3], F["thumb"][3, :3, 3]
    n = (b - a) / np.linalg.norm(b - a)
    cs = [Contact("index", 3, a, n), Contact("thumb", 3, b, -n)]
    g = Grasp(hand, q, cs, (a + b) / 2, np.zeros(6))
    with pytest.warns(HandsDviWarning, match="rank G = 5"):
        r = analyze_grasp(g, None)
    assert r.force_closure  # zero wrench: balanced by a squeeze
