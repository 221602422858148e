from __future__ import annotations

import numpy as np
import pytest
from _grasp_helpers import sphere_contacts

from handsdvi.errors import DataError
from handsdvi.grasp import (
    ashtray_grasp,
    cherry_grasp,
    compliance,
    contact_stiffness,
    controllable_internal_forces,
    controllable_internal_forces_explicit,
    decompose_forces,
    grasp_matrix,
    internal_force_basis,
    joint_stiffness,
    particular_solution,
    passive_internal_forces,
    weighted_right_inverse,
)


def _same_subspace(A: np.ndarray, B: np.ndarray, tol: float = 1e-7) -> bool:
    if A.shape[1] != B.shape[1]:
        return False
    if A.shape[1] == 0:
        return True
    cos = np.linalg.svd(A.T @ B, compute_uv=False)
    return bool(np.all(cos > 1 - tol))


def _random_system(rng: np.random.Generator, nc: int, n: int):  # type: ignore[no-untyped-def]
    cs = sphere_contacts(rng, nc)
    G = grasp_matrix(cs, (0.1, 0.0, 0.05))
    d = G.shape[1]
    J = rng.normal(size=(d, n)) * 0.05
    Kc = contact_stiffness(cs, rng.uniform(300, 3000, size=nc))
    Kq = joint_stiffness(rng.uniform(0.3, 3.0, size=n), n)
    C = compliance(Kc, J, Kq)
    return cs, G, J, C


def test_particular_solution_balances_and_minimises_strain_energy(rng: np.random.Generator) -> None:
    for nc in (3, 5, 11):
        _, G, _, C = _random_system(rng, nc, 8)
        w = rng.normal(size=6)
        f, res = particular_solution(G, C, w)
        assert res < 1e-12
        assert np.allclose(G @ f + w, 0, atol=1e-12)
        assert np.allclose(f, -weighted_right_inverse(G, C) @ w, atol=1e-10)
        # any other balancing force stores more energy
        N = internal_force_basis(G)
        for _ in range(5):
            g = f + N @ rng.normal(size=N.shape[1]) * 0.1
            assert g @ C @ g > f @ C @ f


def test_weighted_right_inverse_is_a_right_inverse(rng: np.random.Generator) -> None:
    _, G, _, C = _random_system(rng, 4, 6)
    assert np.allclose(G @ weighted_right_inverse(G, C), np.eye(6), atol=1e-10)


@pytest.mark.parametrize(
    ("nc", "n", "k"), [(3, 10, 1), (3, 10, 2), (3, 10, 5), (4, 12, 3), (6, 9, 4), (11, 20, 7)]
)
def test_intersection_equals_the_explicit_formulation(
    nc: int, n: int, k: int, rng: np.random.Generator
) -> None:
    for _ in range(3):
        _, G, J, C = _random_system(rng, nc, n)
        S = rng.normal(size=(n, k))
        E = controllable_internal_forces(G, J, S, C)
        Ex = controllable_internal_forces_explicit(G, J, S, C)
        assert np.allclose(E.T @ E, np.eye(E.shape[1]), atol=1e-12)
        assert np.allclose(G @ E, 0.0, atol=1e-12)
        assert E.shape[1] == min(k, G.shape[1] - 6)
        assert _same_subspace(E, Ex)


def test_intersection_with_independent_joints_and_rank_deficient_synergies(
    rng: np.random.Generator,
) -> None:
    _, G, J, C = _random_system(rng, 5, 6)
    E = controllable_internal_forces(G, J, np.eye(6), C)
    assert _same_subspace(E, controllable_internal_forces_explicit(G, J, np.eye(6), C))
    S = rng.normal(size=(6, 1))
    S2 = np.hstack([S, 2 * S])  # a repeated synergy adds nothing
    assert controllable_internal_forces(G, J, S2, C).shape[1] == 1
    # a synergy that moves no contact controls nothing
    Jz = J.copy()
    Jz[:, 0] = 0
    e0 = np.zeros((6, 1))
    e0[0] = 1
    assert controllable_internal_forces(G, Jz, e0, C).shape[1] == 0


def test_active_forces_are_what_synergy_displacements_produce(rng: np.random.Generator) -> None:
    from handsdvi.grasp import quasi_static

    cs = sphere_contacts(rng, 4)
    G = grasp_matrix(cs, (0.1, 0.0, 0.05))
    J = rng.normal(size=(12, 8)) * 0.05
    Kc, Kq = contact_stiffness(cs, 800.0), joint_stiffness(1.5, 8)
    S = rng.normal(size=(8, 2))
    E = controllable_internal_forces(G, J, S, compliance(Kc, J, Kq))
    for _ in range(3):
        dl = quasi_static(G, J, Kc, Kq, S, rng.normal(size=2), np.zeros(6)).dlam
        assert np.allclose(E @ (E.T @ dl), dl, atol=1e-10)  # dl lies in span E


def test_passive_forces_complete_the_active_ones(rng: np.random.Generator) -> None:
    for nc, n, k in ((4, 10, 2), (11, 20, 5), (11, 20, 15)):
        _, G, J, C = _random_system(rng, nc, n)
        S = rng.normal(size=(n, k))
        E = controllable_internal_forces(G, J, S, C)
        P = passive_internal_forces(G, J, S)
        N = internal_force_basis(G)
        assert E.shape[1] + P.shape[1] == N.shape[1]
        assert np.allclose(P.T @ C @ E, 0.0, atol=1e-12)  # C-orthogonal
        assert np.allclose(G @ P, 0, atol=1e-12) and np.allclose((J @ S).T @ P, 0, atol=1e-12)


def test_cherry_dimensions_match_slide_18() -> None:
    g = cherry_grasp()
    C = compliance(contact_stiffness(g.contacts, 1000.0), g.J, joint_stiffness(1.0, 20))
    dec = decompose_forces(g.G, g.J, np.eye(20), C, g.wrench)
    # 3 PCWF: 9 components, rank G 6, 3 internal, all 3 controllable, none passive
    assert (g.G.shape, dec.rank_G, dec.internal.shape[1]) == ((6, 9), 6, 3)
    assert (dec.controllable_dim, dec.passive.shape[1]) == (3, 0)
    assert dec.residual < 1e-12


def test_ashtray_dimensions() -> None:
    g = ashtray_grasp()
    C = compliance(contact_stiffness(g.contacts, 1000.0), g.J, joint_stiffness(1.0, 20))
    dec = decompose_forces(g.G, g.J, np.eye(20), C, g.wrench)
    # 11 PCWF: 33 components, 27 internal; 16 joints move the contacts (no DIP), so 16 are
    # controllable with independent joints and 11 are passive (preload only)
    assert (g.G.shape, dec.rank_G, dec.internal.shape[1]) == ((6, 33), 6, 27)
    assert (dec.controllable_dim, dec.passive.shape[1]) == (16, 11)


def test_decompose_validates(rng: np.random.Generator) -> None:
    _, G, J, C = _random_system(rng, 3, 5)
    with pytest.raises(DataError, match="expected G"):
        decompose_forces(G, J, np.eye(4), C, np.zeros(6))
    with pytest.raises(DataError, match="wrench"):
        decompose_forces(G, J, np.eye(5), C, np.zeros(5))


@pytest.mark.parametrize("kc", [1e2, 1e4, 1e6, 1e7])
def test_intersection_matches_the_quasi_statics_over_stiffness_ratios(kc: float) -> None:
    from handsdvi.grasp import quasi_static

    g = ashtray_grasp()
    rng = np.random.default_rng(7)
    S = rng.normal(size=(20, 4))
    Kc, Kq = contact_stiffness(g.contacts, kc), joint_stiffness(1.0, 20)
    E = controllable_internal_forces(g.G, g.J, S, compliance(Kc, g.J, Kq))
    D = np.column_stack([quasi_static(g.G, g.J, Kc, Kq, S, e, np.zeros(6)).dlam for e in np.eye(4)])
    U = np.linalg.svd(D, full_matrices=False)[0]
    assert _same_subspace(E, U, tol=1e-6)
