"""Random hand models, for the "zero code for a new hand" test (issue 6, item 6).

:func:`random_hand_mjcf` writes the MJCF of a hand that no code of handsdvi has seen: a palm box
and 2-5 fingers around it, each a chain of 2-4 hinges with random link lengths (2.5-5.5 cm) and
random joint axes (the flexion axis across the finger, tilted by up to 25 degrees). Its names
say nothing about which finger is which (``link_<f>_<k>``, ``joint_<f>_<k>``); it has no sites,
no actuators and no hand file, so that importing it exercises every guess of the importer
(fingertips at the kinematic leaves, the palm, the human fingers, the servos). One finger, the
"thumb", sits on the palm's side and points across the others, as an opposable finger does.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["random_hand_mjcf"]


def _v(xs: object) -> str:
    return " ".join(f"{float(x):.6g}" for x in np.ravel(np.asarray(xs, dtype=float)))


def _quat_from_z(z: np.ndarray) -> np.ndarray:
    """A unit quaternion (w, x, y, z) rotating the +z axis onto ``z``."""
    z = z / np.linalg.norm(z)
    c = float(z[2])
    axis = np.cross([0.0, 0.0, 1.0], z)
    s = float(np.linalg.norm(axis))
    if s < 1e-9:
        return np.array([1.0, 0.0, 0.0, 0.0]) if c > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    angle = math.atan2(s, c)
    axis = axis / s
    return np.array([math.cos(angle / 2), *(math.sin(angle / 2) * axis)])


def random_hand_mjcf(seed: int, n_fingers: int | None = None, n_links: int | None = None) -> str:
    """The MJCF text of a random hand (module docstring).

    Parameters
    ----------
    seed : int
        Seed of the generator (the same seed gives the same hand).
    n_fingers : int, optional
        2 to 5; default random.
    n_links : int, optional
        Hinges per finger, 1 to 6; default random (2 to 4) per finger.

    Returns
    -------
    str
    """
    rng = np.random.default_rng(seed)
    m = int(rng.integers(2, 6)) if n_fingers is None else int(n_fingers)
    if not 2 <= m <= 5:
        raise ValueError(f"n_fingers: expected 2 to 5, got {m}")
    if n_links is not None and not 1 <= n_links <= 6:
        raise ValueError(f"n_links: expected 1 to 6, got {n_links}")
    half = np.array([0.04, 0.012 * m + 0.01, 0.01])  # palm half-sizes: fingers along +z
    x = [
        f'<mujoco model="random_hand_{seed}">',
        '<compiler angle="radian"/>',
        '<option timestep="0.002"/>',
        "<worldbody>",
        '<body name="base">',
        f'<geom type="box" size="{_v(half)}" mass="0.3"/>',
    ]
    others = m - 1
    for f in range(m):
        if f == 0:  # the opposable finger: on the palm's front, pointing across the others
            pos = np.array([half[0], 0.0, 0.0])
            direction = np.array([1.0, 0.0, 1.0])
        else:
            y = half[1] * (0.8 - 1.6 * (f - 1) / max(others - 1, 1)) if others > 1 else 0.0
            pos = np.array([0.0, y, half[2]])
            direction = np.array([0.0, 0.0, 1.0])
        q = _quat_from_z(direction)
        x.append(f'<body name="link_{f}_0" pos="{_v(pos)}" quat="{_v(q)}">')
        links = int(rng.integers(2, 5)) if n_links is None else int(n_links)
        depth = 0
        for k in range(links):
            tilt = rng.uniform(-0.44, 0.44)  # up to 25 degrees off the pure flexion axis
            axis = np.array([0.0, math.cos(tilt), math.sin(tilt)])
            if f == 0:
                axis = -axis  # the opposable finger flexes towards the others
            length = float(rng.uniform(0.025, 0.055))
            lo, hi = -float(rng.uniform(0.1, 0.3)), float(rng.uniform(1.2, 1.7))
            x.append(
                f'<joint name="joint_{f}_{k}" type="hinge" axis="{_v(axis)}" '
                f'range="{lo:.4g} {hi:.4g}" damping="0.02" armature="1e-4"/>'
            )
            radius = 0.009 - 0.001 * k
            x.append(
                f'<geom type="capsule" fromto="0 0 0 0 0 {length:.4g}" size="{radius:.4g}" '
                'mass="0.03"/>'
            )
            if k < links - 1:
                x.append(f'<body name="link_{f}_{k + 1}" pos="0 0 {length:.4g}">')
                depth += 1
        x.append("</body>" * (depth + 1))
    x.append("</body></worldbody></mujoco>")
    return "\n".join(x)
