"""Benchmarks of the grasp analysis with soft synergies (seed 000 slides 13-23).

1. One grasp force optimisation of the 11-contact ashtray grasp with all 15 synergies engaged:
   compliance, force decomposition (subspace intersection) and the SOCP (target <= 5 ms).
2. The controllable internal forces alone (the step the two formulations differ in).
3. The full study of one grasp: 15 synergy counts x 5 stiffness values (target <= 1 s).

Both are compared with a naive formulation measured in the same run: the controllable internal
forces from the explicit inverses, ``E = orth((I - G_K^R G) C^-1 J S)`` with
``G_K^R = C^-1 G^T (G C^-1 G^T)^-1``, and the particular solution ``-G_K^R w``, followed by the
same optimiser.
"""

from __future__ import annotations

import numpy as np

from _timing import measure, report
from handsdvi.grasp import (
    analyze_grasp,
    ashtray_grasp,
    compliance,
    contact_stiffness,
    controllable_internal_forces,
    controllable_internal_forces_explicit,
    joint_stiffness,
    optimize_grasp_forces,
    paradigmatic_synergies,
    stiffness_pairs,
    synergy_matrix,
    synergy_sweep,
    weighted_right_inverse,
)
from handsdvi.grasp.analysis import Grasp


def naive_analysis(g: Grasp, S: np.ndarray, kc: float, kq: float) -> float:
    """The explicit-inverse pipeline (one synergy count, one stiffness pair)."""
    Kc = contact_stiffness(g.contacts, kc)
    Kq = joint_stiffness(kq, g.hand.n_joints)
    C = compliance(Kc, g.J, Kq)
    f_p = -weighted_right_inverse(g.G, C) @ g.wrench
    E = controllable_internal_forces_explicit(g.G, g.J, S, C)
    r = optimize_grasp_forces(
        g.contacts, g.G, g.wrench, E, f_p, normal_min=g.normal_min, method="socp"
    )
    return r.cost


def main() -> list[str]:
    rows = []
    g = ashtray_grasp()
    basis, source = paradigmatic_synergies()
    if source != "syngrasp":
        print(f"(../shared absent: {source})")
    S = synergy_matrix(basis, g.hand)
    pairs = stiffness_pairs("contact")

    ours = analyze_grasp(g, basis, 15, kc=1000.0, kq=1.0, method="socp")
    naive = naive_analysis(g, S, 1000.0, 1.0)
    assert ours.force_closure and abs(ours.cost - naive) <= 1e-6 * naive, (ours.cost, naive)
    rows.append(
        report(
            "GFO, ashtray (11 contacts, 15 synergies)",
            measure(
                "analyze_grasp (intersection + SOCP)",
                lambda: analyze_grasp(g, basis, 15, kc=1000.0, kq=1.0, method="socp"),
                calls=200,
            ),
            measure(
                "explicit inverses + SOCP", lambda: naive_analysis(g, S, 1000.0, 1.0), calls=200
            ),
        )
    )

    C = compliance(contact_stiffness(g.contacts, 1000.0), g.J, joint_stiffness(1.0, 20))
    rows.append(
        report(
            "controllable internal forces E alone (33 x 15)",
            measure(
                "subspace intersection", lambda: controllable_internal_forces(g.G, g.J, S, C),
                calls=300, inner=5,
            ),
            measure(
                "explicit inverses",
                lambda: controllable_internal_forces_explicit(g.G, g.J, S, C),
                calls=300, inner=5,
            ),
        )
    )  # fmt: skip

    def sweep() -> None:
        synergy_sweep(g, basis, stiffness=pairs, method="socp")

    def naive_sweep() -> None:
        for kc, kq in pairs:
            for k in range(1, 16):
                naive_analysis(g, S[:, :k], kc, kq)

    rows.append(
        report(
            "sweep, ashtray: 15 synergy counts x 5 stiffness",
            measure("synergy_sweep", sweep, calls=10, warmup=1),
            measure("explicit inverses + SOCP, 75 times", naive_sweep, calls=10, warmup=1),
        )
    )
    return rows


if __name__ == "__main__":
    main()
