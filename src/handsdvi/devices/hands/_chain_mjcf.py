"""MJCF text for serial finger chains: the shared writer of the robot-hand built-ins.

A finger is a list of :class:`Link` (one hinge each, root first): the body's placement in its
parent at zero angle, the hinge axis in the body frame, its range, its phalanx (a capsule from
the joint along the body's ``+x``), its mass and, for spring-loaded joints, the torsion spring.
:func:`chain_xml` nests them and puts the fingertip site on the last one. Used by
:mod:`.builtin_dlr_hit` and :mod:`.builtin_first_hand`; lengths in m, angles in rad, masses in
kg, stiffness in N m/rad.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import ModelError

__all__ = ["HEADER", "Link", "axis_quat", "chain_xml", "fmt", "mat_quat", "vec"]

FloatArray = NDArray[np.float64]

HEADER = (
    '<compiler angle="radian" autolimits="true"/>'
    '<option timestep="0.002" integrator="implicitfast"/>'
    '<default><geom condim="4" friction="1 0.005 0.0001" rgba="0.8 0.7 0.6 1"/></default>'
)
"""Compiler, option and default-geom settings of the generated hands (as the other built-ins)."""


def fmt(x: float) -> str:
    """A number as MJCF text (9 significant digits)."""
    return f"{float(x):.9g}"


def vec(xs: Iterable[float]) -> str:
    """Numbers as one space-separated MJCF attribute value."""
    return " ".join(fmt(float(x)) for x in xs)


def axis_quat(axis: ArrayLike, angle: float) -> FloatArray:
    """Unit quaternion ``(w, x, y, z)`` of a rotation by ``angle`` (rad) about ``axis``."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    h = 0.5 * float(angle)
    return np.array([np.cos(h), *(np.sin(h) * a)])


def mat_quat(R: ArrayLike) -> FloatArray:
    """Unit quaternion ``(w, x, y, z)`` of a rotation matrix (Shepperd's method), shape (4,)."""
    m = np.asarray(R, dtype=np.float64)
    tr = float(np.trace(m))
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    out = np.asarray(q, dtype=np.float64)
    return out / np.linalg.norm(out) * (1.0 if out[0] >= 0.0 else -1.0)


@dataclass(frozen=True)
class Link:
    """One hinge of a finger and the phalanx it turns.

    Parameters
    ----------
    joint : str
        Joint name (the body is ``<joint>_link``).
    pos : tuple of float
        Body origin in the parent body's frame at zero angle (m).
    quat : tuple of float
        Body orientation in the parent's frame, ``(w, x, y, z)``.
    axis : tuple of float
        Hinge axis in the body frame.
    range : tuple of float
        Joint range (rad).
    length : float
        Phalanx length along the body's ``+x`` (m); 0 for a joint without a phalanx of its own
        (the geometry is then a sphere of ``radius``, the knuckle).
    radius : float
        Capsule radius (m).
    mass : float
        Mass of the body (kg), spread over its geometry.
    stiffness : float
        Torsion spring (N m/rad) towards ``springref``; 0 for none.
    springref : float
        Spring rest angle (rad).
    damping : float
        Joint damping (N m s/rad).
    armature : float
        Rotor inertia reflected at the joint (kg m^2).
    torque : float
        Largest actuator torque at the joint (N m, MuJoCo ``actuatorfrcrange``: the drive's
        limit, whatever servo the importer adds); 0 for no limit.
    """

    joint: str
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    axis: tuple[float, float, float]
    range: tuple[float, float]
    length: float
    radius: float
    mass: float
    stiffness: float = 0.0
    springref: float = 0.0
    damping: float = 0.02
    armature: float = 1e-4
    torque: float = 0.0


def _joint(link: Link) -> str:
    spring = (
        f' stiffness="{fmt(link.stiffness)}" springref="{fmt(link.springref)}"'
        if link.stiffness > 0.0
        else ""
    )
    limit = (
        f' actuatorfrcrange="{fmt(-link.torque)} {fmt(link.torque)}"' if link.torque > 0.0 else ""
    )
    return (
        f'<joint name="{link.joint}" type="hinge" axis="{vec(link.axis)}" '
        f'range="{vec(link.range)}" damping="{fmt(link.damping)}" '
        f'armature="{fmt(link.armature)}"{spring}{limit}/>'
    )


def chain_xml(
    links: Sequence[Link], tip_site: str, *, pad: float = 0.0, rgba: str | None = None
) -> str:
    """The nested bodies of one finger, fingertip site on the last link's end.

    Parameters
    ----------
    links : sequence of Link
        Root first; the last one must have a phalanx (``length > 0``).
    tip_site : str
        Name of the fingertip site, at the last phalanx's end (its capsule is shortened by its
        radius so that the rounded end reaches the site).
    pad : float, optional
        Radius of a fingertip pad sphere (m) centred one pad radius before the tip on the
        phalanx's palmar side (``+z`` of the last body); 0 for none.
    rgba : str, optional
        Colour of the finger's geoms.

    Returns
    -------
    str
        MJCF ``<body>`` elements (closed).

    Raises
    ------
    ModelError
        No links, or a last link without a phalanx.
    """
    if not links or links[-1].length <= 0.0:
        raise ModelError(
            f"chain_xml: expected at least one link, the last with a phalanx (length > 0); got "
            f"{len(links)} links{', the last of length 0' if links else ''}. Give the fingertip "
            "link a length."
        )
    colour = f' rgba="{rgba}"' if rgba else ""
    x: list[str] = []
    for i, link in enumerate(links):
        x.append(f'<body name="{link.joint}_link" pos="{vec(link.pos)}" quat="{vec(link.quat)}">')
        x.append(_joint(link))
        last = i == len(links) - 1
        if link.length <= 0.0:
            x.append(
                f'<geom type="sphere" size="{fmt(link.radius)}" mass="{fmt(link.mass)}"{colour}/>'
            )
            continue
        end = link.length - (link.radius if last else 0.0)
        if last and pad > 0.0:
            x.append(
                f'<geom type="capsule" fromto="0 0 0 {fmt(end)} 0 0" size="{fmt(link.radius)}" '
                f'mass="{fmt(0.7 * link.mass)}"{colour}/>'
            )
            zc = link.radius - pad  # the pad's palmar face flush with the capsule's
            x.append(
                f'<geom name="{tip_site}_pad" type="sphere" size="{fmt(pad)}" '
                f'pos="{fmt(link.length - pad)} 0 {fmt(zc)}" mass="{fmt(0.3 * link.mass)}"'
                f"{colour}/>"
            )
        else:
            x.append(
                f'<geom type="capsule" fromto="0 0 0 {fmt(end)} 0 0" size="{fmt(link.radius)}" '
                f'mass="{fmt(link.mass)}"{colour}/>'
            )
        if last:
            x.append(f'<site name="{tip_site}" pos="{fmt(link.length)} 0 0" size="0.003"/>')
    x.append("</body>" * len(links))
    return "".join(x)
