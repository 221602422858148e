"""Posture tracking by an extended Kalman filter on the joint angles (seed 000 slide 41).

Seed 000 slide 41: "observability, model parameters estimation and posture reconstruction using
nonlinear filters (EKF)". The filter here:

* state ``x = [q, q_dot]`` (40,): the 20 joint angles (rad) and their rates (rad/s);
* process: constant velocity with white acceleration noise of spectral density ``accel_psd``
  (rad^2/s^3), ``q+ = q + dt q_dot``, ``q_dot+ = q_dot``, ``Q = psd [[dt^3/3, dt^2/2],
  [dt^2/2, dt]]`` per joint; optionally the rates decay with time constant ``tau`` (s);
* measurement: the stacked *visible* markers ``z = h(q) + v``, ``v ~ N(0, r I)`` with ``r =
  noise^2`` (m^2), ``h`` and ``H = [dh/dq, 0]`` from :class:`~handsdvi.mocap.model.MarkerModel`;
  hidden markers are dropped from the update (their rows removed), a frame with none is a pure
  prediction;
* optional synergy prior (seed 000 slide 42, "hand posture reconstruction with inaccurate data
  using a-priori information"): a pseudo-measurement ``q = mu + w`` at every frame with the
  Gaussian of the first ``k`` synergies of a :class:`~handsdvi.synergy.SynergyBasis` fitted on
  training postures, ``cov(w) = kappa (S_k diag(lambda_k) S_k^T + sigma_r^2 (I - S_k S_k^T))``
  (``lambda`` the synergy variances, ``sigma_r^2`` the mean variance of the discarded ones).
  Where the markers see a joint, their information (of order ``|dx/dq|^2 / noise^2``, 10^3 per
  frame and rad^2) swamps the prior's; where they do not (a hidden fingertip), the estimate is
  drawn to the minimum-variance reconstruction from the joints they do see. ``kappa =
  prior_frames`` spreads the prior over that many frames, since it is applied at each;
* after each update the angles are clipped to the joint limits.

Update in information form. With ``Lp`` the prior's information (0 without one), ``G = H_q^T
H_q / r + Lp`` (20 x 20) and ``g = H_q^T (z - h) / r + Lp (mu - q)``, the Kalman correction is
``dx = P[:, q] (G P_qq + I)^-1 g`` and ``P+ = P - P[:, q] (G P_qq + I)^-1 G P[q, :]``: the
push-through identity ``H^T (H P H^T + R)^-1 = (H^T R^-1 H P + I)^-1 H^T R^-1`` keeps every
solve at 20 x 20 whatever the number of visible markers, and the markers' part of ``G`` is
block diagonal (one 4 x 4 block per finger). The tuning (``accel_psd = 20``, ``tau = 0.3 s``,
``k = 9``, ``kappa = 100``) was chosen on the reaches of West & Hogan subjects 4 and 5 with the
prior fitted on subjects 1-3, none of which is tracked by the held-out experiment.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dgesv as _dgesv

from handsdvi._checks import check_float
from handsdvi.errors import DataError
from handsdvi.kinematics import JOINT_NAMES_20, ParadigmaticHand
from handsdvi.mocap.model import MarkerModel
from handsdvi.synergy import SynergyBasis

__all__ = ["PostureEKF"]

FloatArray = NDArray[np.float64]

_N = 20
_START = np.array([0.0 if n.endswith("_ABD") else 0.3 for n in JOINT_NAMES_20])
_START.setflags(write=False)


class PostureEKF:
    """Extended Kalman filter of the 20 joint angles from marker frames.

    Parameters
    ----------
    model : MarkerModel
        The tracker's hand (calibrated geometry) and layout.
    rate : float
        Frame rate (Hz); ``dt = 1 / rate``.
    noise : float, optional
        Marker noise standard deviation (m) assumed by the filter; default 0.5 mm.
    accel_psd : float, optional
        Spectral density of the angular acceleration noise (rad^2/s^3); default 20.
    tau : float or None, optional
        Time constant (s) of the rate decay (default 0.3 s); ``None``: pure constant velocity.
    prior : SynergyBasis, optional
        A 20-D joint-space basis for the synergy pseudo-measurement (names must be
        :data:`~handsdvi.kinematics.JOINT_NAMES_20`).
    prior_k : int, optional
        Synergies kept in the prior's covariance; default 9.
    prior_frames : float, optional
        ``kappa``: the prior's covariance is inflated by this factor; default 100.
    q0 : array_like, shape (20,), optional
        Initial angles (rad), also the start of :meth:`initialise`; default the prior's mean
        posture, or without a prior a slightly flexed hand (0.3 rad on every flexion and on
        ``T_ROT``, abductions 0). Not the flat hand: there a finger is straight, the singular
        posture between the two solutions of a knuckle-and-fingertip reach (the middle marker
        hidden), and Gauss-Newton may leave it on the hyperextended side. Initial covariance:
        ``(0.5 rad)^2`` on the angles, ``(2 rad/s)^2`` on the rates.

    Raises
    ------
    DataError
        Non-positive or non-finite parameters, or a prior of the wrong size.

    Notes
    -----
    :meth:`step` is the hot path: no checks, a ``(M, 3)`` frame with NaN rows for hidden
    markers.
    """

    def __init__(
        self,
        model: MarkerModel,
        rate: float,
        noise: float = 0.0005,
        accel_psd: float = 20.0,
        tau: float | None = 0.3,
        prior: SynergyBasis | None = None,
        prior_k: int = 9,
        prior_frames: float = 100.0,
        q0: ArrayLike | None = None,
    ) -> None:
        self.model = model
        self.dt = 1.0 / check_float("rate", rate, positive=True)
        self.r = check_float("noise", noise, positive=True) ** 2
        psd = check_float("accel_psd", accel_psd, positive=True)
        dt = self.dt
        F = np.eye(2 * _N)
        F[:_N, _N:] = dt * np.eye(_N)
        if tau is not None:
            F[_N:, _N:] *= np.exp(-dt / check_float("tau", tau, positive=True))
        self.F = F
        q1 = np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]]) * psd
        self.Q = np.kron(q1, np.eye(_N))
        lim = ParadigmaticHand().limits
        self._lo, self._hi = lim[:, 0].copy(), lim[:, 1].copy()
        self._prior_info = np.zeros((_N, _N))
        self._prior_mean = np.zeros(_N)
        if prior is not None:
            if prior.n_dims != _N or tuple(prior.names) != JOINT_NAMES_20:
                raise DataError(
                    f"prior: expected a joint-space basis of the 20-DoF hand (names "
                    f"{JOINT_NAMES_20}), got {prior.n_dims} coordinates {prior.names[:4]}..."
                )
            k = int(prior_k)
            if not 1 <= k <= prior.n_components:
                raise DataError(f"prior_k: expected 1..{prior.n_components}, got {prior_k}")
            kappa = check_float("prior_frames", prior_frames, positive=True)
            lam = np.asarray(prior.variances[:k], dtype=float)
            rest = prior.variances[k:]
            if not (np.all(np.isfinite(lam)) and np.all(lam > 0)):
                raise DataError(
                    "prior: expected a fitted basis with positive variances (SynergyBasis.fit); "
                    f"got {lam}"
                )
            resid = float(np.mean(rest)) if rest.size and np.all(np.isfinite(rest)) else 1e-4
            Sk = np.linalg.qr(prior.S[:, :k])[0]
            N = np.eye(_N) - Sk @ Sk.T
            info = Sk @ np.diag(1.0 / lam) @ Sk.T + N / max(resid, 1e-8)
            self._prior_info = 0.5 * (info + info.T) / kappa
            self._prior_mean = np.array(prior.mean)
        self.has_prior = prior is not None
        if q0 is not None:
            q_init = np.asarray(q0, dtype=float)
        elif prior is not None:
            q_init = np.clip(prior.mean, self._lo, self._hi)
        else:
            q_init = _START.copy()
        if q_init.shape != (_N,) or not np.all(np.isfinite(q_init)):
            raise DataError(f"q0: expected 20 finite angles (rad), got shape {q_init.shape}")
        self.x = np.concatenate([q_init, np.zeros(_N)])
        self.P = np.diag(np.r_[np.full(_N, 0.5**2), np.full(_N, 2.0**2)])
        self._eye = np.eye(_N)
        self._moving = model.moving
        self._chain_sum = (model.moving_chain[None, :] == np.arange(5)[:, None]).astype(float)
        self._five = np.arange(5)

    @property
    def q(self) -> FloatArray:
        """Current angle estimate (rad), shape (20,) (a view)."""
        return self.x[:_N]

    def predict(self) -> None:
        """Propagate the state and covariance by one frame."""
        self.x = self.F @ self.x
        self.P = self.F @ self.P @ self.F.T + self.Q

    def update(self, frame: FloatArray) -> None:
        """Correct with one frame of markers (M, 3), NaN rows = hidden."""
        q = self.x[:_N]
        X, C = self.model.positions_and_blocks(q)  # (M, 3), (Ms, 4, 3)
        nu = frame[self._moving] - X[self._moving]  # (Ms, 3), NaN where hidden
        hidden = np.isnan(nu[:, 0])
        nu[hidden] = 0.0
        C[hidden] = 0.0  # a hidden marker's rows leave the update
        # G and g of the markers are block diagonal, one 4 x 4 block per chain.
        Gb = self._chain_sum @ np.einsum("mja,mia->mji", C, C).reshape(-1, 16)  # (5, 16)
        gb = self._chain_sum @ np.einsum("mja,ma->mj", C, nu)  # (5, 4)
        G = self._prior_info.copy()
        Gv = G.reshape(5, 4, 5, 4)
        Gv[self._five, :, self._five, :] += Gb.reshape(5, 4, 4) / self.r
        g = gb.reshape(_N) / self.r + self._prior_info @ (self._prior_mean - q)
        P = self.P
        Pq = P[:, :_N]  # (40, 20)
        A = G @ P[:_N, :_N] + self._eye
        _, _, w, info = _dgesv(A, np.column_stack([g, G @ P[:_N, :]]), 1, 1)
        if info != 0:  # singular: cannot happen with P_qq > 0; skip the correction
            return
        self.x += Pq @ w[:, 0]
        P = P - Pq @ w[:, 1:]
        self.P = 0.5 * (P + P.T)
        np.clip(self.x[:_N], self._lo, self._hi, out=self.x[:_N])

    def step(self, frame: FloatArray) -> FloatArray:
        """Predict, then correct with ``frame`` (M, 3); return the angles (rad), shape (20,)."""
        self.predict()
        self.update(frame)
        return self.x[:_N].copy()

    def initialise(self, frame: FloatArray, iterations: int = 15) -> FloatArray:
        """Set the angles by damped Gauss-Newton on one frame (the first of a stream).

        Gauss-Newton runs from several starts -- the current state, the flat hand, a slightly
        flexed hand and, with a prior, its mean posture -- and the fit with the smallest marker
        residual wins (ties: the first): with a marker hidden, a finger's reach can have two
        solutions, and the clipped, hyperextended one leaves a residual.

        Parameters
        ----------
        frame : ndarray, shape (M, 3)
            Markers (m), NaN rows hidden.
        iterations : int, optional
            Gauss-Newton steps per start (default 15).

        Returns
        -------
        ndarray, shape (20,)
            The fitted angles (rad), also the filter's state (rates zero).
        """
        vis = ~np.isnan(frame[:, 0])
        rows = np.repeat(vis, 3)
        starts = [self.x[:_N].copy(), np.zeros(_N), _START.copy()]
        if self.has_prior:
            starts.append(np.clip(self._prior_mean, self._lo, self._hi))
        lam = 1e-6  # m^2/rad^2: a small Levenberg damping keeps unseen joints at their start
        best, best_cost = starts[0], np.inf
        for q in starts:
            for _ in range(iterations):
                X, H = self.model.positions_and_jacobian(q)
                Hq = H[rows]
                nu = (frame[vis] - X[vis]).ravel()
                dq = np.linalg.solve(Hq.T @ Hq + lam * self._eye, Hq.T @ nu)
                q = np.clip(q + dq, self._lo, self._hi)
                if np.max(np.abs(dq)) < 1e-7:
                    break
            X = self.model.positions(q)
            cost = float(np.sum((frame[vis] - X[vis]) ** 2))
            if cost < best_cost - 1e-12:
                best, best_cost = q, cost
        self.x[:_N] = best
        self.x[_N:] = 0.0
        return best.copy()

    def run(self, frames: ArrayLike) -> FloatArray:
        """Track a whole stream: initialise on the first frame, then :meth:`step`.

        Parameters
        ----------
        frames : array_like, shape (N, M, 3)
            Marker frames (m), NaN = hidden.

        Returns
        -------
        ndarray, shape (N, 20)
            Angle estimates (rad).

        Raises
        ------
        DataError
            If the frames do not have M markers of 3 coordinates.
        """
        Z = np.asarray(frames, dtype=float)
        M = self.model.n_markers
        if Z.ndim != 3 or Z.shape[1:] != (M, 3):
            raise DataError(f"frames: expected shape (N, {M}, 3), got {Z.shape}")
        out = np.empty((Z.shape[0], _N))
        if Z.shape[0] == 0:
            return out
        out[0] = self.initialise(Z[0])
        for i in range(1, Z.shape[0]):
            out[i] = self.step(Z[i])
        return out
