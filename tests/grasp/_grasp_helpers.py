"""Contact sets shared by the grasp tests (a uniquely named module, not conftest)."""

from __future__ import annotations

import numpy as np

from handsdvi.grasp import Contact


def sphere_contacts(
    rng: np.random.Generator,
    n: int,
    radius: float = 0.03,
    center: tuple[float, float, float] = (0.1, 0.0, 0.05),
    mu: float = 0.5,
    type_: str = "pcwf",
) -> list[Contact]:
    """n contacts at random points of a sphere, normals towards the centre."""
    c = np.asarray(center)
    out = []
    fingers = ["thumb", "index", "middle", "ring", "little"]
    for i in range(n):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        kw = {"mu_torsion": 0.005} if type_ == "soft" else {}
        out.append(Contact(fingers[i % 5], 3, c + radius * u, -u, type=type_, mu=mu, **kw))
    return out


def spread_contacts(n: int, radius: float = 0.03, mu: float = 0.5) -> list[Contact]:
    """n contacts spread evenly (golden spiral) on a sphere at the origin."""
    out = []
    fingers = ["thumb", "index", "middle", "ring", "little"]
    g = np.pi * (3.0 - np.sqrt(5.0))
    for i in range(n):
        z = 1.0 - 2.0 * (i + 0.5) / n
        r = np.sqrt(1.0 - z * z)
        u = np.array([r * np.cos(g * i), r * np.sin(g * i), z])
        out.append(Contact(fingers[i % 5], 3, radius * u, -u, mu=mu))
    return out
