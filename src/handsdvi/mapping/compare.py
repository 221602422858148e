"""Kinematic and force-domain synergy mappings compared on one grasp (seed 000 slides 5, 16-23).

Every mapping gives the robot ``k`` synergies (actuator space, ``n_a x k``) from the human's
``S_h`` (20 x k):

* a kinematic mapping ``a = M(q_h)`` (``joint``, ``fingertip``, ``virtual-sphere``, ``auto``)
  gives its Jacobian along each human synergy at the human grasp posture ``q_g``, by central
  differences (:func:`kinematic_synergies`)::

      s_r,c = (M(q_g + h s_c / |s_c|) - M(q_g - h s_c / |s_c|)) / (2 h)

  (``h = 0.01`` rad; the mapping is reset and brought to ``q_g`` first, so incremental
  mappings integrate from their open posture; the fingertip mapping iterates to convergence).
  The derivative is taken about the mapped posture ``M(q_g)`` and used at the robot's grasp
  posture (:func:`~handsdvi.mapping.force_domain.robot_grasp`), which differs from it: a
  kinematic mapping knows nothing of the object.
* the force-domain mapping gives :func:`~handsdvi.mapping.force_domain.force_domain_synergies`
  (``force-domain``: the human's internal forces reproduced, eq. 2; ``force-domain-anchored``:
  its anchored variant, the robot's optimal squeeze first).

Each set is engaged ``1..k`` columns at a time on the robot's grasp of the same object
(:func:`~handsdvi.grasp.synergy_sweep`, joint-space synergies ``C S_r``, the same contact and
joint stiffness as the human's, rigid synergies): force closure is the feasibility of the grasp
force optimisation problem of slide 16 with those synergies, the cost its optimum
``||lambda||_2`` (N). :func:`compare_mappings` also records the human's own sweep and the
robot's independent actuators (every actuator a synergy), the bound no synergy choice can beat.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.grasp.analysis import Grasp, SweepResult, synergy_sweep
from handsdvi.grasp.optimize import GraspResult, Method
from handsdvi.mapping.base import HandMapping, HandPair, make_mapping, mapping_names
from handsdvi.mapping.force_domain import RobotGrasp, force_domain_synergies, robot_grasp

__all__ = [
    "COST_RTOL",
    "FORCE_ANCHORED",
    "FORCE_DOMAIN",
    "KINEMATIC_MAPPINGS",
    "Dominance",
    "MappingComparison",
    "Violation",
    "compare_mappings",
    "kinematic_synergies",
]

FloatArray = NDArray[np.float64]

KINEMATIC_MAPPINGS: tuple[str, ...] = ("joint", "fingertip", "virtual-sphere", "auto")
"""The registered kinematic mappings compared by default."""

FORCE_DOMAIN = "force-domain"
"""The label of the force-domain mapping (eq. 2 of :mod:`~handsdvi.mapping.force_domain`)."""

FORCE_ANCHORED = "force-domain-anchored"
"""The label of its anchored variant (the robot's optimal squeeze as the first synergy)."""

_PARAMS: Mapping[str, Mapping[str, object]] = MappingProxyType(
    {"fingertip": MappingProxyType({"iterations": 60})}
)


def kinematic_synergies(
    mapping: HandMapping, q_h: ArrayLike, S_h: ArrayLike, step: float = 0.01
) -> FloatArray:
    """A mapping's Jacobian along each human synergy at ``q_h`` (module docstring).

    Parameters
    ----------
    mapping : HandMapping
    q_h : array_like, shape (20,)
        The human posture about which to differentiate (rad).
    S_h : array_like, shape (20, k)
        Human synergies; each column is normalised to unit length for the step and the
        difference scaled back, so column ``c`` is ``dM/dq S_h[:, c]``.
    step : float
        ``h`` (rad), > 0.

    Returns
    -------
    ndarray, shape (n_a, k)

    Raises
    ------
    DataError
        A posture or synergies of the wrong shape, or a non-positive step.
    """
    q = np.asarray(q_h, dtype=np.float64).reshape(-1)
    S = np.asarray(S_h, dtype=np.float64)
    if q.shape != (20,) or not np.all(np.isfinite(q)):
        raise DataError(f"q_h: expected 20 finite joint angles (rad), got shape {q.shape}")
    if S.ndim != 2 or S.shape[0] != 20 or not np.all(np.isfinite(S)):
        raise DataError(f"S_h: expected a finite (20, k) synergy matrix, got shape {S.shape}")
    h = check_float("step", step, positive=True)
    out = np.zeros((mapping.robot.lower.size, S.shape[1]))
    for c in range(S.shape[1]):
        norm = float(np.linalg.norm(S[:, c]))
        if norm == 0.0:
            continue
        u = S[:, c] / norm
        mapping.reset()
        mapping.map(q)
        plus = np.array(mapping.map(q + h * u))
        minus = np.array(mapping.map(q - h * u))
        out[:, c] = (plus - minus) * (norm / (2.0 * h))
    return out


COST_RTOL = 1e-6
"""Relative tolerance of the cost comparisons of :meth:`MappingComparison.dominance`."""


class Violation(NamedTuple):
    """A count where a kinematic mapping beats the force-domain one.

    The kinematic mapping is force closure and the force-domain one is not, or costs more
    (N; ``inf`` where not force closure).
    """

    mapping: str
    n_synergies: int
    kinematic_cost: float
    force_cost: float


class Dominance(NamedTuple):
    """The must-show of the comparison (:meth:`MappingComparison.dominance`).

    Attributes
    ----------
    full_set : bool
        No violation with all the synergies engaged.
    every_count : bool
        No violation at any count.
    violations : tuple of Violation
    """

    full_set: bool
    every_count: bool
    violations: tuple[Violation, ...]


@dataclass(frozen=True, eq=False)
class MappingComparison:
    """Force closure and cost of each mapping's synergies on one grasp (a frozen value).

    Attributes
    ----------
    robot_grasp : RobotGrasp
        The robot's grasp of the human's object.
    synergies : Mapping of str to ndarray, shape (n_a, k)
        Each mapping's robot synergies (actuator space), by name; ``force-domain`` and
        ``force-domain-anchored`` last.
    sweeps : Mapping of str to SweepResult
        Each mapping's sweep over ``1..k`` synergies (one stiffness pair).
    human : SweepResult
        The human's own sweep on its grasp.
    independent : GraspResult
        The robot with every actuator controlled independently.
    """

    robot_grasp: RobotGrasp
    synergies: Mapping[str, FloatArray]
    sweeps: Mapping[str, SweepResult]
    human: SweepResult
    independent: GraspResult

    @property
    def names(self) -> tuple[str, ...]:
        """The mappings compared, kinematic ones first."""
        return tuple(self.sweeps)

    def force_closure(self, name: str) -> NDArray[np.bool_]:
        """Force closure per count (k,) of mapping ``name``."""
        return np.asarray(self.sweeps[name].force_closure[0])

    def cost(self, name: str) -> FloatArray:
        """Cost per count (k,) of mapping ``name`` (N; inf where not force closure)."""
        return np.asarray(self.sweeps[name].cost[0])

    def first_force_closure(self, name: str) -> int | None:
        """The smallest number of synergies that is force closure (None: never)."""
        return self.sweeps[name].first_force_closure()[0]

    @property
    def kinematic(self) -> tuple[str, ...]:
        """The kinematic mappings compared."""
        return tuple(n for n in self.sweeps if n not in (FORCE_DOMAIN, FORCE_ANCHORED))

    def dominance(self, force: str = FORCE_DOMAIN, rtol: float = COST_RTOL) -> Dominance:
        """Check that ``force`` is force closure wherever a kinematic mapping is, at no higher cost.

        Compared count by count; a cost is "no higher" within ``rtol`` relative and 1e-9 N.

        Parameters
        ----------
        force : str
            ``force-domain`` or ``force-domain-anchored``.
        rtol : float
            Relative cost tolerance.

        Returns
        -------
        Dominance
        """
        fc_f, c_f = self.force_closure(force), self.cost(force)
        counts = self.sweeps[force].n_synergies
        bad = []
        for name in self.kinematic:
            fc_k, c_k = self.force_closure(name), self.cost(name)
            for j, n in enumerate(counts):
                ok = fc_f[j] and float(c_f[j]) <= float(c_k[j]) * (1.0 + rtol) + 1e-9
                if fc_k[j] and not ok:
                    bad.append(Violation(name, int(n), float(c_k[j]), float(c_f[j])))
        last = int(counts[-1])
        return Dominance(
            full_set=not any(v.n_synergies == last for v in bad),
            every_count=not bad,
            violations=tuple(bad),
        )


def compare_mappings(
    pair: HandPair,
    human: Grasp,
    S_h: ArrayLike,
    *,
    mappings: Sequence[str] = KINEMATIC_MAPPINGS,
    kc: float = 1000.0,
    kq: float = 1.0,
    method: Method = "auto",
    rg: RobotGrasp | None = None,
) -> MappingComparison:
    """Compare the kinematic mappings and the force-domain one on ``human``'s object.

    Parameters
    ----------
    pair : HandPair
        The paradigmatic hand and an :class:`~handsdvi.mapping.imported.ActuatedHand`.
    human : Grasp
        The human grasp (e.g. :func:`~handsdvi.grasp.cherry_grasp`).
    S_h : array_like, shape (20, k)
        Human synergies (first ``k`` compared).
    mappings : sequence of str
        Registered kinematic mappings to compare (default :data:`KINEMATIC_MAPPINGS`).
    kc, kq : float
        Contact (N/m) and joint (N m/rad) stiffness, both hands.
    method : {"auto", "socp", "qp", "lp"}
        Grasp force optimiser.
    rg : RobotGrasp, optional
        A placement already made by :func:`robot_grasp` for this pair and grasp.

    Returns
    -------
    MappingComparison

    Raises
    ------
    DataError
        An unknown mapping name, bad synergies or stiffness.
    ModelError
        The robot cannot grasp the object (see :func:`robot_grasp`).
    """
    names = tuple(mappings)
    unknown = [m for m in names if m not in mapping_names()]
    if unknown:
        raise DataError(
            f"mappings: unknown {unknown}; expected registered kinematic mappings from "
            f"{mapping_names()} (the force-domain ones are always added)"
        )
    S = np.asarray(S_h, dtype=np.float64)
    kc = check_float("kc", kc, positive=True)
    kq = check_float("kq", kq, positive=True)
    rg = robot_grasp(pair, human) if rg is None else rg
    syn: dict[str, FloatArray] = {}
    for name in names:
        m = make_mapping(name, pair, **dict(_PARAMS.get(name, {})))
        syn[name] = kinematic_synergies(m, human.q, S)
    syn[FORCE_DOMAIN] = force_domain_synergies(pair, rg, S, kc=kc, kq=kq)
    syn[FORCE_ANCHORED] = force_domain_synergies(
        pair, rg, S, kc=kc, kq=kq, anchor=True, method=method
    )
    stiff = ((kc, kq),)
    sweeps = {
        name: synergy_sweep(rg.grasp, rg.C @ Sr, stiffness=stiff, method=method)
        for name, Sr in syn.items()
    }
    human_sweep = synergy_sweep(human, S, stiffness=stiff, method=method)
    indep = synergy_sweep(rg.grasp, rg.C, [rg.C.shape[1]], stiffness=stiff, method=method)
    for arr in syn.values():
        arr.setflags(write=False)
    return MappingComparison(
        robot_grasp=rg,
        synergies=MappingProxyType(syn),
        sweeps=MappingProxyType(sweeps),
        human=human_sweep,
        independent=indep.results[0][0],
    )
