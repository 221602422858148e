"""Grasp force optimisation with synergies (seed 000, slide 16).

Given the decomposition of :mod:`.forces`, the contact components that resist the external
wrench ``w`` are ``lambda = lambda_p + lambda_0 + E y`` (``lambda_p`` the particular solution,
``lambda_0`` a fixed passive preload, zero by default, ``E`` the synergy-controllable internal
forces); the grasp force optimisation problem (GFOP) chooses ``y``::

    minimise    ||lambda||_2                       (the cost of slides 19-23)
    subject to  lambda_i in the friction cone of contact i
                f_min <= f_n,i <= f_max            (normal components, optional)

Equilibrium ``G lambda + w = 0`` holds by construction (``G E = 0``, ``G lambda_p = -w``).
Feasibility of the GFOP is force closure *for that set of synergies* (slide 16): the engaged
synergies can produce internal forces that keep every contact inside its cone while resisting
``w``. With ``f_min > 0`` every unilateral contact must press on the object.

Methods
-------
``"socp"``
    Second-order cone program solved by Clarabel: the exact Coulomb cones
    ``||f_t|| <= mu f_n`` (soft fingers: the elliptic cone of :mod:`.contacts`) and the epigraph
    ``||lambda||_2 <= t`` of the cost, minimise ``t``.
``"qp"``
    Linearised cones: inscribed pyramids of ``m`` sides (conservative: a pyramid solution is
    inside the true cone), same cost squared, a QP solved by Clarabel.
``"lp"``
    Inscribed pyramids and the linear cost ``sum_i f_n,i`` (the total squeezing), solved by
    SciPy's HiGHS; needs no Clarabel.
``"auto"``
    ``"socp"`` when Clarabel is installed, otherwise ``"lp"``.

Clarabel is an optional dependency (``pip install 'handsdvi[solver]'``); it is imported only
when a method needs it. Every returned solution is checked: the equilibrium residual and the
largest cone violation are reported in :class:`GraspResult`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.optimize
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError, ModelError
from handsdvi.grasp.contacts import Contact, contact_offsets

__all__ = [
    "CONE_TOL",
    "GraspResult",
    "Method",
    "cone_violation",
    "optimize_grasp_forces",
    "pyramid_edges",
]

FloatArray = NDArray[np.float64]
Method = Literal["auto", "socp", "qp", "lp"]
_METHODS = ("auto", "socp", "qp", "lp")

CONE_TOL = 1e-6
"""Accepted cone / bound violation of a solution, N per N of ``max(1, ||lambda||)``."""

_MARGIN = 1e-7  # the solver sees cones shrunk by this relative amount, so answers sit inside


@dataclass(frozen=True, eq=False)
class GraspResult:
    """The outcome of one grasp force optimisation (a frozen value).

    Attributes
    ----------
    n_synergies : int
        Number of engaged synergies (0 when not given, e.g. independent joints).
    force_closure : bool
        Whether the GFOP is feasible (slide 16): force closure with these synergies.
    cost : float
        ``||lambda||_2`` of the solution (N, with the moments of soft/complete contacts in
        N m); ``inf`` when infeasible.
    contact_forces : ndarray, shape (nc, 3)
        Contact forces applied by the hand on the object (N), world frame; NaN when infeasible.
    controllable_dim : int
        ``dim E``, the number of synergy-controllable internal force directions.
    status : str
        ``"solved"``, ``"infeasible"``, ``"unbalanceable"`` (``w`` outside ``range G``) or the
        solver's own status in lower case.
    solver : str
        Which method produced the answer (``"clarabel-socp"``, ``"clarabel-qp-pyramid"``,
        ``"highs-lp-pyramid"``, ``"direct"`` when ``E`` is empty).
    components : ndarray, shape (d,)
        The stacked contact components ``lambda`` (NaN when infeasible).
    y : ndarray, shape (m,)
        Coordinates of the active internal forces (NaN when infeasible).
    equilibrium_residual : float
        ``||G lambda + w||`` (N, N m); NaN when infeasible.
    max_cone_violation : float
        Largest violation of a friction cone or normal bound (N); <= 0 strictly inside.
    """

    n_synergies: int
    force_closure: bool
    cost: float
    contact_forces: FloatArray
    controllable_dim: int
    status: str
    solver: str
    components: FloatArray
    y: FloatArray
    equilibrium_residual: float
    max_cone_violation: float

    def normal_forces(self, contacts: Sequence[Contact]) -> FloatArray:
        """Normal components ``f_n,i = n_i . f_i`` (N), shape (nc,)."""
        normals = np.array([c.normal for c in contacts])
        return np.asarray(np.einsum("ij,ij->i", self.contact_forces, normals), dtype=np.float64)


def pyramid_edges(m: int) -> tuple[FloatArray, float]:
    """Face directions of an inscribed ``m``-sided friction pyramid.

    The pyramid's cross-section is the regular ``m``-gon inscribed in the circle
    ``||f_t|| = mu f_n`` with a vertex on ``t1``; face ``k`` is ``d_k . f_t <= mu cos(pi/m) f_n``
    with ``d_k = (cos a_k, sin a_k)``, ``a_k = (2k + 1) pi / m``.

    Parameters
    ----------
    m : int
        Number of sides, >= 3.

    Returns
    -------
    D : ndarray, shape (m, 2)
        Face directions in the ``(t1, t2)`` plane.
    c : float
        ``cos(pi/m)``.
    """
    if isinstance(m, bool) or not isinstance(m, int | np.integer) or m < 3:
        raise DataError(f"pyramid_sides: expected an integer >= 3, got {m!r}.")
    a = (2.0 * np.arange(m) + 1.0) * math.pi / m
    return np.column_stack([np.cos(a), np.sin(a)]), math.cos(math.pi / m)


def _frames(contacts: Sequence[Contact]) -> FloatArray:
    return np.stack([c.frame for c in contacts])  # (nc, 3, 3), columns t1, t2, n


def cone_violation(
    contacts: Sequence[Contact],
    components: ArrayLike,
    normal_min: float = 0.0,
    normal_max: float | None = None,
) -> FloatArray:
    """Violation of each contact's friction cone and normal bounds (N), shape (nc,).

    PCWF: ``||f_t|| - mu f_n``; soft: ``sqrt(||f_t||^2/mu^2 + m_n^2/mu_t^2) - f_n``; complete:
    no cone. Then ``max`` with ``f_min - f_n`` and ``f_n - f_max`` for unilateral contacts.
    Non-positive values mean the contact is inside (or on) its cone and bounds.

    Parameters
    ----------
    contacts : sequence of Contact
    components : array_like, shape (d,)
        Stacked contact components.
    normal_min, normal_max : float, optional
        Normal-force bounds (N).

    Returns
    -------
    ndarray, shape (nc,)
    """
    lam = np.asarray(components, dtype=np.float64)
    off = contact_offsets(contacts)
    out = np.empty(len(contacts))
    for i, c in enumerate(contacts):
        f = lam[off[i] : off[i] + 3]
        fn = float(c.normal @ f)
        ft = float(np.linalg.norm(f - fn * c.normal))
        if c.type == "pcwf":
            v = ft - c.mu * fn
        elif c.type == "soft":
            mut = float(c.mu_torsion or 1.0)
            v = math.hypot(ft / c.mu, float(lam[off[i] + 3]) / mut) - fn
        else:
            out[i] = -math.inf
            continue
        v = max(v, normal_min - fn)
        if normal_max is not None:
            v = max(v, fn - normal_max)
        out[i] = v
    return out


def _clarabel() -> Any:
    try:
        import clarabel
    except ImportError as e:  # pragma: no cover - exercised only without the optional solver
        raise ModelError(
            "the 'socp' and 'qp' grasp force optimisation methods need the Clarabel solver; "
            "install it with `pip install 'handsdvi[solver]'` (or `pip install clarabel`), or "
            "use method='lp'."
        ) from e
    return clarabel


def _has_clarabel() -> bool:
    try:
        import clarabel  # noqa: F401
    except ImportError:  # pragma: no cover
        return False
    return True


def _settings(clarabel: Any) -> Any:
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_feas = 1e-10
    s.tol_gap_abs = 1e-10
    s.tol_gap_rel = 1e-10
    s.max_iter = 200
    return s


def _unilateral_rows(
    contacts: Sequence[Contact],
    off: tuple[int, ...],
    d: int,
    normal_min: float,
    normal_max: float | None,
) -> tuple[FloatArray, FloatArray]:
    """Rows ``a`` and offsets ``b`` with ``a lambda + b >= 0`` for the normal bounds."""
    rows: list[FloatArray] = []
    bs: list[float] = []
    for i, c in enumerate(contacts):
        if c.type == "complete":
            continue
        r = np.zeros(d)
        r[off[i] : off[i] + 3] = c.normal
        rows.append(r)
        bs.append(-normal_min)
        if normal_max is not None:
            rows.append(-r)
            bs.append(float(normal_max))
    if not rows:
        return np.zeros((0, d)), np.zeros(0)
    return np.array(rows), np.array(bs)


def _pyramid_rows(contacts: Sequence[Contact], off: tuple[int, ...], d: int, m: int) -> FloatArray:
    """Rows ``a`` with ``a lambda >= 0`` for the inscribed pyramids (soft: cylinder split)."""
    D, cm = pyramid_edges(m)
    rows: list[FloatArray] = []
    for i, c in enumerate(contacts):
        if c.type == "complete":
            continue
        R = c.frame
        t1, t2, n = R[:, 0], R[:, 1], R[:, 2]
        mu = c.mu * (1.0 - _MARGIN)
        if c.type == "pcwf":
            scale_t, scale_m = 1.0, 0.0
        else:  # ||(f_t/mu, m/mu_t)|| <= f_n is implied by ||f_t|| <= mu f_n / sqrt2 and
            scale_t = scale_m = 1.0 / math.sqrt(2.0)  # |m| <= mu_t f_n / sqrt2
        for dk in D:
            r = np.zeros(d)
            r[off[i] : off[i] + 3] = scale_t * mu * cm * n - (dk[0] * t1 + dk[1] * t2)
            rows.append(r)
        if c.type == "soft":
            mut = float(c.mu_torsion or 1.0) * (1.0 - _MARGIN)
            for sgn in (1.0, -1.0):
                r = np.zeros(d)
                r[off[i] : off[i] + 3] = scale_m * mut * n
                r[off[i] + 3] = -sgn
                rows.append(r)
    return np.array(rows) if rows else np.zeros((0, d))


def _solve_socp(
    contacts: Sequence[Contact],
    off: tuple[int, ...],
    base: FloatArray,
    E: FloatArray,
    normal_min: float,
    normal_max: float | None,
) -> tuple[str, FloatArray | None]:
    clarabel = _clarabel()
    d, m = E.shape
    nv = m + 1  # y, t
    blocks_A: list[FloatArray] = []
    blocks_b: list[FloatArray] = []
    cones: list[Any] = []
    Ab, bb = _unilateral_rows(contacts, off, d, normal_min * (1.0 + _MARGIN) + 1e-12, normal_max)
    if Ab.shape[0]:
        # s = Ab (base + E y) + bb >= 0  ->  s = b - A x with A = -Ab E, b = Ab base + bb
        A = np.zeros((Ab.shape[0], nv))
        A[:, :m] = -(Ab @ E)
        blocks_A.append(A)
        blocks_b.append(Ab @ base + bb)
        cones.append(clarabel.NonnegativeConeT(Ab.shape[0]))
    for i, c in enumerate(contacts):
        if c.type == "complete":
            continue
        R = c.frame
        sl = slice(off[i], off[i] + 3)
        if c.type == "pcwf":
            T = np.vstack([c.mu * (1.0 - _MARGIN) * R[:, 2], R[:, 0], R[:, 1]])  # (3, 3)
            Mi = np.zeros((3, d))
            Mi[:, sl] = T
        else:
            mut = float(c.mu_torsion or 1.0)
            Mi = np.zeros((4, d))
            Mi[0, sl] = R[:, 2] * (1.0 - _MARGIN)
            Mi[1, sl] = R[:, 0] / c.mu
            Mi[2, sl] = R[:, 1] / c.mu
            Mi[3, off[i] + 3] = 1.0 / mut
        A = np.zeros((Mi.shape[0], nv))
        A[:, :m] = -(Mi @ E)
        blocks_A.append(A)
        blocks_b.append(Mi @ base)
        cones.append(clarabel.SecondOrderConeT(Mi.shape[0]))
    # epigraph (t, base + E y) in SOC(d + 1)
    A = np.zeros((d + 1, nv))
    A[0, m] = -1.0
    A[1:, :m] = -E
    blocks_A.append(A)
    blocks_b.append(np.concatenate([[0.0], base]))
    cones.append(clarabel.SecondOrderConeT(d + 1))
    q = np.zeros(nv)
    q[m] = 1.0
    P = sp.csc_matrix((nv, nv))
    Aall = sp.csc_matrix(np.vstack(blocks_A))
    ball = np.concatenate(blocks_b)
    sol = clarabel.DefaultSolver(P, q, Aall, ball, cones, _settings(clarabel)).solve()
    return _status(clarabel, sol.status), np.asarray(sol.x[:m], dtype=np.float64)


def _status(clarabel: Any, st: Any) -> str:
    S = clarabel.SolverStatus
    if st == S.Solved:
        return "solved"
    if st == S.AlmostSolved:
        return "almost_solved"
    if st in (S.PrimalInfeasible, S.AlmostPrimalInfeasible):
        return "infeasible"
    return str(st).lower()


def _solve_qp(
    contacts: Sequence[Contact],
    off: tuple[int, ...],
    base: FloatArray,
    E: FloatArray,
    normal_min: float,
    normal_max: float | None,
    sides: int,
) -> tuple[str, FloatArray | None]:
    clarabel = _clarabel()
    d = E.shape[0]
    Ab, bb = _unilateral_rows(contacts, off, d, normal_min * (1.0 + _MARGIN) + 1e-12, normal_max)
    Ap = _pyramid_rows(contacts, off, d, sides)
    Arows = np.vstack([Ab, Ap])
    boff = np.concatenate([bb, np.zeros(Ap.shape[0])])
    # a (base + E y) + b >= 0  ->  s = (a base + b) - (-a E) y
    A = -(Arows @ E)
    b = Arows @ base + boff
    EtE = E.T @ E
    P = sp.csc_matrix(np.triu(2.0 * EtE))
    q = 2.0 * (E.T @ base)
    cones = [clarabel.NonnegativeConeT(A.shape[0])] if A.shape[0] else []
    sol = clarabel.DefaultSolver(P, q, sp.csc_matrix(A), b, cones, _settings(clarabel)).solve()
    return _status(clarabel, sol.status), np.asarray(sol.x, dtype=np.float64)


def _solve_lp(
    contacts: Sequence[Contact],
    off: tuple[int, ...],
    base: FloatArray,
    E: FloatArray,
    normal_min: float,
    normal_max: float | None,
    sides: int,
) -> tuple[str, FloatArray | None]:
    d, m = E.shape
    Ab, bb = _unilateral_rows(contacts, off, d, normal_min * (1.0 + _MARGIN) + 1e-12, normal_max)
    Ap = _pyramid_rows(contacts, off, d, sides)
    Arows = np.vstack([Ab, Ap])
    boff = np.concatenate([bb, np.zeros(Ap.shape[0])])
    # a (base + E y) + b >= 0  ->  (-a E) y <= a base + b
    nsum = np.zeros(d)
    for i, c in enumerate(contacts):
        if c.type != "complete":
            nsum[off[i] : off[i] + 3] = c.normal
    res = scipy.optimize.linprog(
        c=E.T @ nsum,
        A_ub=-(Arows @ E),
        b_ub=Arows @ base + boff,
        bounds=[(None, None)] * m,
        method="highs",
    )
    if res.status == 0:
        return "solved", np.asarray(res.x, dtype=np.float64)
    if res.status == 2:
        return "infeasible", None
    if res.status == 3:
        return "unbounded", None
    return f"highs_status_{res.status}", None


def optimize_grasp_forces(
    contacts: Sequence[Contact],
    G: FloatArray,
    w: ArrayLike,
    E: FloatArray,
    f_p: FloatArray,
    *,
    preload: FloatArray | None = None,
    normal_min: float = 0.0,
    normal_max: float | None = None,
    method: Method = "auto",
    pyramid_sides: int = 8,
    n_synergies: int = 0,
) -> GraspResult:
    """Solve the grasp force optimisation problem of seed 000 slide 16.

    Parameters
    ----------
    contacts : sequence of Contact
        ``nc`` contacts, ``d`` stacked components.
    G : ndarray, shape (6, d)
        Grasp matrix (used to check the equilibrium of the answer).
    w : array_like, shape (6,)
        External wrench on the object (N, N m).
    E : ndarray, shape (d, m)
        Basis of the controllable internal forces (``G E = 0``), e.g.
        :func:`~handsdvi.grasp.forces.controllable_internal_forces`; ``m`` may be 0.
    f_p : ndarray, shape (d,)
        Particular solution, ``G f_p = -w`` (:func:`~handsdvi.grasp.forces.particular_solution`).
    preload : ndarray, shape (d,), optional
        Fixed passive internal preload added to ``f_p`` (``G preload = 0``); default zero.
    normal_min : float, optional
        Lower bound on every unilateral contact's normal force (N), >= 0. Default 0.
    normal_max : float, optional
        Upper bound (N), > ``normal_min``. Default none.
    method : {"auto", "socp", "qp", "lp"}, optional
        See the module docstring. Default ``"auto"``.
    pyramid_sides : int, optional
        Sides of the linearised cones (``"qp"``, ``"lp"``), >= 3. Default 8.
    n_synergies : int, optional
        Recorded in the result.

    Returns
    -------
    GraspResult
        ``force_closure`` is True exactly when a solution was found and it satisfies the cones
        and bounds to :data:`CONE_TOL` and the equilibrium to round-off.

    Raises
    ------
    DataError
        Shapes that do not match, bad bounds or method.
    ModelError
        ``"socp"``/``"qp"`` without Clarabel installed.
    """
    cs = tuple(contacts)
    off = contact_offsets(cs)
    d = off[-1]
    wa = np.asarray(w, dtype=np.float64).reshape(-1)
    if G.shape != (6, d) or E.ndim != 2 or E.shape[0] != d or f_p.shape != (d,) or wa.shape != (6,):
        raise DataError(
            f"expected G (6, {d}), E ({d}, m), f_p ({d},), w (6,) for {len(cs)} contacts with "
            f"{d} components; got G {G.shape}, E {E.shape}, f_p {f_p.shape}, w {wa.shape}."
        )
    if method not in _METHODS:
        raise DataError(f"method: expected one of {_METHODS}, got {method!r}.")
    if not (math.isfinite(normal_min) and normal_min >= 0.0):
        raise DataError(f"normal_min: expected a finite force >= 0 (N), got {normal_min!r}.")
    if normal_max is not None and not (normal_max > normal_min and math.isfinite(normal_max)):
        raise DataError(
            f"normal_max: expected a finite force > normal_min = {normal_min} (N), got "
            f"{normal_max!r}."
        )
    base = f_p if preload is None else f_p + np.asarray(preload, dtype=np.float64)
    m = E.shape[1]
    nc = len(cs)
    scale = max(1.0, float(np.linalg.norm(wa)))
    if float(np.linalg.norm(G @ base + wa)) > 1e-8 * scale:
        return _infeasible(n_synergies, nc, d, m, "unbalanceable", "direct")
    if method == "auto":
        method = "socp" if _has_clarabel() else "lp"
    solver = {
        "socp": "clarabel-socp",
        "qp": "clarabel-qp-pyramid",
        "lp": "highs-lp-pyramid",
    }[method]
    y: FloatArray | None
    if m == 0:
        status, y, solver = "solved", np.zeros(0), "direct"
    elif method == "socp":
        status, y = _solve_socp(cs, off, base, E, normal_min, normal_max)
    elif method == "qp":
        status, y = _solve_qp(cs, off, base, E, normal_min, normal_max, pyramid_sides)
    else:
        status, y = _solve_lp(cs, off, base, E, normal_min, normal_max, pyramid_sides)
    if y is None or status not in ("solved", "almost_solved") or not np.all(np.isfinite(y)):
        return _infeasible(n_synergies, nc, d, m, status, solver)
    lam = base + E @ y
    viol = float(np.max(cone_violation(cs, lam, normal_min, normal_max), initial=-math.inf))
    res = float(np.linalg.norm(G @ lam + wa))
    ok = viol <= CONE_TOL * max(1.0, float(np.linalg.norm(lam))) and res <= 1e-8 * max(
        scale, float(np.linalg.norm(lam))
    )
    if not ok:
        st = "infeasible" if m == 0 else f"{status}_inaccurate"
        return dataclasses.replace(
            _infeasible(n_synergies, nc, d, m, st, solver), max_cone_violation=viol
        )
    forces = np.stack([lam[off[i] : off[i] + 3] for i in range(nc)])
    return GraspResult(
        n_synergies=int(n_synergies),
        force_closure=True,
        cost=float(np.linalg.norm(lam)),
        contact_forces=forces,
        controllable_dim=m,
        status="solved",
        solver=solver,
        components=lam,
        y=np.asarray(y, dtype=np.float64),
        equilibrium_residual=res,
        max_cone_violation=viol,
    )


def _infeasible(n_syn: int, nc: int, d: int, m: int, status: str, solver: str) -> GraspResult:
    return GraspResult(
        n_synergies=int(n_syn),
        force_closure=False,
        cost=math.inf,
        contact_forces=np.full((nc, 3), np.nan),
        controllable_dim=m,
        status=status,
        solver=solver,
        components=np.full(d, np.nan),
        y=np.full(m, np.nan),
        equilibrium_residual=math.nan,
        max_cone_violation=math.nan,
    )
