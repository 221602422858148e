"""The SoftHand's hand disturbance model and its least-squares identification.

Seed 004 eq. 1-4 (and seed 002 App. B eq. 10, 12). All quantities are on the motor side of the
gearbox (seed 004, footnote 1): motor angle ``q`` (rad), velocity ``q_dot`` (rad/s), torque
(N m). The motor obeys ``J_n q_ddot = K_tn I - tau_dist`` with
``tau_dist = tau_model + tau_int`` (eq. 1-2), and the hand model torque is the tendon elasticity
plus a friction that is viscous in the speed and Coulomb-like in the tendon tension (eq. 3)::

    tau_f = D_1 q_dot + n_s1 K_te (q - q_o)      q_dot > 0  (closing)
    tau_f = D_2 q_dot - n_s2 K_te (q - q_o)      q_dot < 0  (opening)

so that (the consistent form of eq. 4; seed 004 prints ``(1 + n_si)`` for both branches, which
contradicts its own eq. 3 for the opening branch; seed 002 eq. 10 has the sign right)::

    tau_model = (1 + n_s1) K_te (q - q_o) + D_1 q_dot      closing
    tau_model = (1 - n_s2) K_te (q - q_o) + D_2 q_dot      opening

The model is linear in ``(q - q_o, q_dot)`` on each branch, with slope
``K_close = (1 + n_s1) K_te`` or ``K_open = (1 - n_s2) K_te``: what least squares identifies
(seed 002 Table I lists exactly these two coefficients per branch). With one Coulomb coefficient
for both directions (``n_s1 = n_s2``, the physics of a tendon sliding on its sheaths) the tendon
stiffness and the friction coefficient follow: ``K_te = (K_close + K_open) / 2``,
``n_s = (K_close - K_open) / (K_close + K_open)``.

Near standstill the friction branch is undefined (stiction); :meth:`HandModel.torque` blends the
two branches linearly for ``|q_dot| < v_blend``, which keeps the feed-forward continuous.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from handsdvi._checks import check_float
from handsdvi.errors import DataError

__all__ = ["HandModel", "Identification", "identify_hand_model"]


@dataclass(frozen=True)
class HandModel:
    """Identified hand disturbance model, seed 004 eq. 4 (motor side).

    Parameters
    ----------
    K_close, K_open : float
        Position coefficients (N m/rad) of the closing and opening branches,
        ``(1 + n_s1) K_te`` and ``(1 - n_s2) K_te``.
    D_close, D_open : float
        Viscous coefficients (N m s/rad) of the two branches.
    q_o : float
        Motor angle at rest, hand open (rad).
    v_blend : float
        Half-width (rad/s) of the standstill band in which the branches are blended.
    """

    K_close: float
    K_open: float
    D_close: float
    D_open: float
    q_o: float = 0.0
    v_blend: float = 0.05

    def __post_init__(self) -> None:
        for name in ("K_close", "K_open", "D_close", "D_open", "q_o"):
            check_float(name, getattr(self, name))
        check_float("v_blend", self.v_blend, positive=True)

    @classmethod
    def from_physical(
        cls,
        K_te: float,
        n_s_close: float,
        n_s_open: float,
        D_close: float,
        D_open: float,
        q_o: float = 0.0,
    ) -> HandModel:
        """Build from tendon stiffness ``K_te`` and Coulomb coefficients (seed 004 eq. 3)."""
        check_float("K_te", K_te, positive=True)
        for name, v in (("n_s_close", n_s_close), ("n_s_open", n_s_open)):
            check_float(name, v, nonnegative=True)
        return cls((1 + n_s_close) * K_te, (1 - n_s_open) * K_te, D_close, D_open, q_o)

    @property
    def K_te(self) -> float:
        """Tendon stiffness (N m/rad) assuming one Coulomb coefficient for both directions."""
        return 0.5 * (self.K_close + self.K_open)

    @property
    def n_s(self) -> float:
        """Coulomb coefficient assuming ``n_s1 = n_s2``."""
        return (self.K_close - self.K_open) / (self.K_close + self.K_open)

    def torque(self, q: float, q_dot: float) -> float:
        """Model torque ``tau_model(q, q_dot)`` (N m) of one sample (hot path, no checks)."""
        dq = q - self.q_o
        close = self.K_close * dq + self.D_close * q_dot
        open_ = self.K_open * dq + self.D_open * q_dot
        if q_dot >= self.v_blend:
            return close
        if q_dot <= -self.v_blend:
            return open_
        w = 0.5 * (1.0 + q_dot / self.v_blend)
        return w * close + (1.0 - w) * open_

    def interaction(
        self,
        tau_dist: float,
        q: float,
        q_dot: float,
        tension_friction: bool = True,
        q_dot_now: float | None = None,
        previous: float = 0.0,
    ) -> float:
        """The interaction torque that explains a total disturbance ``tau_dist`` (hot path).

        Moving (``|q_dot| >= v_blend``), the branch of the direction of motion applies:
        ``tau_int = tau_dist - tau_model``, divided by the branch's tension gain
        ``K_branch / K_te`` (``1 + n_s1`` closing, ``1 - n_s2`` opening) when
        ``tension_friction``: the Coulomb friction grows with the tendon tension (seed 004
        eq. 3), and an interaction raises that tension like the elasticity does.

        Near standstill (stiction, and every reversal of motion) dry friction can take any
        value between its two branches, so the disturbance only bounds the interaction:
        ``(tau_dist - close) / g_close <= tau_int <= (tau_dist - open) / g_open``. The estimate
        is then the ``previous`` one projected onto that interval: a free hand stays at zero
        (no spurious peak at reversals), a grasp keeps its torque through the stick phase of a
        reversal, and only a disturbance outside the band moves the estimate.

        An observer passes low-passed ``q`` and ``q_dot`` (delayed like ``tau_dist``) and the
        current velocity estimate ``q_dot_now``: the motor counts as moving only when both
        agree; a motor that has just stopped is in the friction band at once, even while the
        low-passed velocity still says it moves.
        """
        dq = q - self.q_o
        close = self.K_close * dq + self.D_close * q_dot
        open_ = self.K_open * dq + self.D_open * q_dot
        kte = self.K_te
        g_close = self.K_close / kte if tension_friction and kte > 0.0 else 1.0
        g_open = self.K_open / kte if tension_friction and kte > 0.0 else 1.0
        now = q_dot if q_dot_now is None else q_dot_now
        if q_dot >= self.v_blend and now >= self.v_blend:
            return (tau_dist - close) / g_close
        if q_dot <= -self.v_blend and now <= -self.v_blend:
            return (tau_dist - open_) / g_open
        lo = (tau_dist - close) / g_close
        hi = (tau_dist - open_) / g_open
        if lo > hi:  # q below q_o: the branches swap
            lo, hi = hi, lo
        return min(max(previous, lo), hi)

    def torques(self, q: ArrayLike, q_dot: ArrayLike) -> np.ndarray:
        """Vectorised :meth:`torque` on arrays of equal shape."""
        qa = np.asarray(q, dtype=np.float64)
        va = np.asarray(q_dot, dtype=np.float64)
        dq = qa - self.q_o
        w = np.clip(0.5 * (1.0 + va / self.v_blend), 0.0, 1.0)
        close = self.K_close * dq + self.D_close * va
        open_ = self.K_open * dq + self.D_open * va
        return np.asarray(w * close + (1.0 - w) * open_)

    def as_dict(self) -> dict[str, float]:
        """Parameters by name (the keys of ``handsdvi softhand identify``)."""
        return {
            "K_close": self.K_close,
            "K_open": self.K_open,
            "D_close": self.D_close,
            "D_open": self.D_open,
            "K_te": self.K_te,
            "n_s": self.n_s,
            "q_o": self.q_o,
        }


class Identification(NamedTuple):
    """Result of :func:`identify_hand_model`."""

    model: HandModel
    n_close: int
    n_open: int
    rms_residual_close: float
    rms_residual_open: float


def identify_hand_model(
    q: ArrayLike,
    q_dot: ArrayLike,
    tau: ArrayLike,
    q_o: float = 0.0,
    v_min: float | None = None,
    lowpass_pole: float | None = None,
    q_range: tuple[float, float] | None = None,
) -> Identification:
    """Identify the two branches of the hand model by least squares (seed 002 eq. 12).

    For each branch ``theta = Phi^+ Y`` with regressors ``Phi = [q - q_o, q_dot]`` and
    ``Y = tau`` (the model torque measured in free motion, e.g. ``K_tn I`` corrected for
    inertia by the disturbance observer of seed 004 eq. 5). Samples with ``|q_dot| < v_min``
    (standstill, where friction is undetermined) are left out.

    Parameters
    ----------
    q, q_dot, tau : (N,) arrays
        Motor angle (rad), velocity (rad/s) and model torque (N m) of quasi-static sweeps,
        closing and opening (seed 002 App. B: 10 % closure per second).
    q_o : float
        Motor angle at rest (rad).
    v_min : float, optional
        Standstill threshold (rad/s); default 20 % of the median ``|q_dot|``.
    lowpass_pole : float, optional
        When ``tau`` comes out of a first-order low-pass ``y_k = a y_{k-1} + (1 - a) u_k``
        (the observer of seed 004 eq. 5), its pole ``a``. The regressors are then filtered by
        the same low-pass before the fit, so that the filter's delay does not leak into the
        coefficients (during a ramp the lag ``K q_dot / lambda`` is of the size of the viscous
        term ``D q_dot`` itself).
    q_range : (float, float), optional
        Use only samples with ``q_range[0] < q < q_range[1]`` (rad): the linear model of eq. 4
        holds away from the open end (slack tendon, open-side stops) and from full closure
        (joint limits), and samples there would bias the intercept, i.e. ``D``.

    Returns
    -------
    Identification

    Raises
    ------
    DataError
        Shapes differ, non-finite values, or a branch has fewer than 10 moving samples.
    """
    arrays = [np.asarray(a, dtype=np.float64).reshape(-1) for a in (q, q_dot, tau)]
    qa, va, ta = arrays
    if not (qa.shape == va.shape == ta.shape):
        raise DataError(
            f"q, q_dot, tau: expected equal lengths, got {qa.shape}, {va.shape}, {ta.shape}"
        )
    if not all(np.all(np.isfinite(a)) for a in arrays):
        raise DataError("q, q_dot, tau: expected finite values (drop NaN/Inf samples first)")
    thr = 0.2 * float(np.median(np.abs(va))) if v_min is None else float(v_min)
    Xq, Xv = qa - q_o, va
    if lowpass_pole is not None:
        from scipy.signal import lfilter

        a = float(lowpass_pole)
        if not 0.0 <= a < 1.0:
            raise DataError(f"lowpass_pole: expected 0 <= a < 1, got {lowpass_pole}")
        Xq = lfilter([1.0 - a], [1.0, -a], Xq, zi=[a * Xq[0]])[0]
        Xv = lfilter([1.0 - a], [1.0, -a], Xv, zi=[a * Xv[0]])[0]
    inside = np.ones(qa.size, dtype=bool)
    if q_range is not None:
        inside = (Xq + q_o > q_range[0]) & (Xq + q_o < q_range[1])
    fits: list[tuple[np.ndarray, int, float]] = []
    for name, mask in (
        ("closing", (va > thr) & (Xv > thr) & inside),
        ("opening", (va < -thr) & (Xv < -thr) & inside),
    ):
        n = int(mask.sum())
        if n < 10:
            raise DataError(
                f"{name} branch: need at least 10 moving samples (|q_dot| > {thr:.3g} rad/s), "
                f"got {n}; record both a closing and an opening sweep"
            )
        Phi = np.column_stack([Xq[mask], Xv[mask]])
        theta, *_ = np.linalg.lstsq(Phi, ta[mask], rcond=None)
        resid = ta[mask] - Phi @ theta
        fits.append((theta, n, float(np.sqrt(np.mean(resid**2)))))
    (tc, nc, rc), (to, no, ro) = fits
    model = HandModel(
        K_close=float(tc[0]),
        K_open=float(to[0]),
        D_close=float(tc[1]),
        D_open=float(to[1]),
        q_o=q_o,
    )
    return Identification(model, nc, no, rc, ro)
