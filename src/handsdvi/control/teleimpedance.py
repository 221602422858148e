"""Synergy-driven teleimpedance of the Pisa-IIT SoftHand (seed 004 §III, §V-VII).

Single-neuron maps (seed 004 §III)
----------------------------------
The normalised envelopes of FDS and EDC (:mod:`handsdvi.control.emg`) drive two single-neuron
networks with a "modified hyperbolic tangent" activation, exactly as the seed writes them::

    q_s = a_q [1 - exp(-b_q (FDS - EDC))] / [1 + exp(-b_q (FDS - EDC))]
    K_s = a_k [1 - exp(-b_k (FDS + EDC))] / [1 + exp(-b_k (FDS + EDC))]

``q_s`` is the motor position synergy reference, ``K_s`` the stiffness synergy reference. Since
``(1 - e^{-x}) / (1 + e^{-x}) = tanh(x / 2)`` the code evaluates the identical, overflow-free
``a tanh(b x / 2)``. ``a`` sets the output range ``(-a, a)``, ``b`` the slope (``a b / 2`` at 0).
The units of ``q_s`` and ``K_s`` are those of the references they are identified against (seed
004 Fig. 5 reports ``a_q = 1, b_q = 5.03, a_k = 1.87, b_k = 0.579`` for one subject, which
suggests normalised references; :class:`VariableStiffnessController` takes ``K_s`` in N m/rad,
or a normalised ``K_s`` times ``stiffness_scale``).

Identification (seed 004 §III)
------------------------------
Twenty open/close trials identify the postural map and twenty co-contraction trials (5 levels x
4) the stiffness map, by nonlinear least squares (``scipy.optimize.least_squares``, analytic
Jacobian, ``b > 0``) on the even-numbered trials; the odd-numbered trials evaluate it. Trials are
numbered from 1 as in the seed: trials 2, 4, ... (Python indices 1, 3, ...) identify, trials
1, 3, ... (indices 0, 2, ...) evaluate. The evaluation error is::

    NRMSE = sqrt(mean((y_hat - y)^2)) / (max(y) - min(y))

pooled over all samples of the evaluation trials, normalised by the range of the reference over
them (a per-trial range would vanish for the constant reference of a co-contraction trial). The
seed reports 16.4 % (postural) and 11.8 % (stiffness), averaged over two subjects.

Controller (seed 004 §V, §VI, Fig. 1, Fig. 5)
---------------------------------------------
The outer loop is a position controller whose gain is the stiffness::

    tau_ref = K (q_ref - q) - D q_dot,        I_ref = tau_ref / K_tn

with ``K = 40`` N m/rad (Stiff), ``K = 10`` N m/rad (Compliant) or ``K = clip(K_s, K_min, K_max)``,
``K_max = 50`` N m/rad (Teleimpedance). The seed chose the lower bound "experimentally, to
balance ... grasp compliance and good tracking" without giving it; the default ``K_min = 10``
N m/rad is the Compliant gain, the lowest gain the seed shows to track "fairly well" (§VII-B).

All quantities are on the motor side of the gearbox (seed 004, footnote 1): ``q`` is the motor
shaft angle (rad), ``tau`` the motor-side torque (N m), ``K`` N m/rad of motor angle. With the
gear ratio ``N = 84`` (:data:`GEAR_RATIO`) an ideal gearbox gives output angle ``q / N``, output
torque ``N tau`` and output stiffness ``N^2 K``. The inner current loop, the disturbance
feed-forward ``I_dist`` and the observer live elsewhere (:mod:`handsdvi.control.softhand_loop`).

Vibrotactile feedback (seed 004 §V-VI)
--------------------------------------
The observed interaction torque "was experimentally scaled and fit to the input voltage range of
the vibration motor": :class:`VibrotactileMap`, a clipped linear map of ``|tau_int|``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from handsdvi._checks import check_float
from handsdvi.errors import DataError

__all__ = [
    "COMPLIANT_STIFFNESS",
    "GEAR_RATIO",
    "K_MAX",
    "K_MIN_DEFAULT",
    "STIFF_STIFFNESS",
    "ControllerMode",
    "MapFit",
    "TeleimpedanceModel",
    "VariableStiffnessController",
    "VibrotactileMap",
    "fit_postural_map",
    "fit_stiffness_map",
    "identify_teleimpedance",
    "modified_tanh",
    "nrmse",
    "postural_reference",
    "stiffness_reference",
]

STIFF_STIFFNESS = 40.0
"""Stiff mode gain (N m/rad), seed 004 Fig. 5a."""
COMPLIANT_STIFFNESS = 10.0
"""Compliant mode gain (N m/rad), seed 004 Fig. 5b."""
K_MAX = 50.0
"""Largest teleimpedance gain (N m/rad), seed 004 §VII-B."""
K_MIN_DEFAULT = COMPLIANT_STIFFNESS
"""Default lowest teleimpedance gain (N m/rad): not given by the seed, see the module docstring."""
GEAR_RATIO = 84.0
"""SoftHand gearbox reduction (seed 004 §II, footnote 1)."""


def _array(name: str, x: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(x)
    if a.dtype.kind not in "iuf":
        raise DataError(f"{name}: expected real numbers, got dtype {a.dtype}")
    a = np.asarray(a, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise DataError(f"{name}: expected finite values, got NaN/inf")
    return a


def _out(a: NDArray[np.float64]) -> float | NDArray[np.float64]:
    return float(a) if a.ndim == 0 else a


# -- the single-neuron maps ------------------------------------------------------------------
@overload
def modified_tanh(x: float, a: float, b: float) -> float: ...
@overload
def modified_tanh(x: ArrayLike, a: float, b: float) -> NDArray[np.float64]: ...
def modified_tanh(x: ArrayLike, a: float, b: float) -> float | NDArray[np.float64]:
    """The seed's activation ``a (1 - e^{-b x}) / (1 + e^{-b x}) = a tanh(b x / 2)``.

    Parameters
    ----------
    x : float or array_like
        Network input (dimensionless: a difference or sum of normalised envelopes).
    a, b : float
        Output range and shape gains.

    Returns
    -------
    float or ndarray, shape of ``x``
        Output in ``(-|a|, |a|)``, units of ``a``.

    Raises
    ------
    DataError
        Non-finite input or gains.
    """
    a_, b_ = check_float("a", a), check_float("b", b)
    return _out(a_ * np.tanh(0.5 * b_ * _array("x", x)))


def _inputs(fds: ArrayLike, edc: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    f, e = _array("fds", fds), _array("edc", edc)
    try:
        f, e = np.broadcast_arrays(f, e)
    except ValueError as exc:
        raise DataError(
            f"fds, edc: expected arrays of the same shape, got {f.shape} and {e.shape}"
        ) from exc
    return f, e


@overload
def postural_reference(fds: float, edc: float, a_q: float, b_q: float) -> float: ...
@overload
def postural_reference(
    fds: ArrayLike, edc: ArrayLike, a_q: float, b_q: float
) -> NDArray[np.float64]: ...
def postural_reference(
    fds: ArrayLike, edc: ArrayLike, a_q: float, b_q: float
) -> float | NDArray[np.float64]:
    """Postural synergy reference, seed 004 §III.

    ``q_s = a_q [1 - e^{-b_q (FDS - EDC)}] / [1 + e^{-b_q (FDS - EDC)}]``.

    Parameters
    ----------
    fds, edc : float or array_like, same shape
        Normalised FDS and EDC envelopes (dimensionless, ``[0, ~1]``).
    a_q, b_q : float
        Range (units of ``q_s``) and shape (dimensionless) gains.

    Returns
    -------
    float or ndarray
        ``q_s``, motor position reference in the units of ``a_q``.

    Raises
    ------
    DataError
        Non-finite values or shapes that do not broadcast.
    """
    f, e = _inputs(fds, edc)
    return modified_tanh(f - e, a_q, b_q)


@overload
def stiffness_reference(fds: float, edc: float, a_k: float, b_k: float) -> float: ...
@overload
def stiffness_reference(
    fds: ArrayLike, edc: ArrayLike, a_k: float, b_k: float
) -> NDArray[np.float64]: ...
def stiffness_reference(
    fds: ArrayLike, edc: ArrayLike, a_k: float, b_k: float
) -> float | NDArray[np.float64]:
    """Stiffness synergy reference, seed 004 §III.

    ``K_s = a_k [1 - e^{-b_k (FDS + EDC)}] / [1 + e^{-b_k (FDS + EDC)}]``.

    Parameters
    ----------
    fds, edc : float or array_like, same shape
        Normalised FDS and EDC envelopes (dimensionless, ``[0, ~1]``).
    a_k, b_k : float
        Range (units of ``K_s``, e.g. N m/rad) and shape (dimensionless) gains.

    Returns
    -------
    float or ndarray
        ``K_s`` in the units of ``a_k``.

    Raises
    ------
    DataError
        Non-finite values or shapes that do not broadcast.
    """
    f, e = _inputs(fds, edc)
    return modified_tanh(f + e, a_k, b_k)


# -- identification --------------------------------------------------------------------------
class MapFit(NamedTuple):
    """One identified single-neuron map ``y = a tanh(b x / 2)``.

    Attributes
    ----------
    a, b : float
        Identified gains (``b > 0``).
    nrmse : float
        NRMSE on the odd-numbered (evaluation) trials, as a fraction (0.164 = 16.4 %).
    nrmse_train : float
        NRMSE on the even-numbered (identification) trials.
    n_train, n_test : int
        Samples used for identification and evaluation.
    """

    a: float
    b: float
    nrmse: float
    nrmse_train: float
    n_train: int
    n_test: int


@dataclass(frozen=True)
class TeleimpedanceModel:
    """Identified postural and stiffness maps of seed 004 §III.

    Attributes
    ----------
    a_q, b_q : float
        Postural map gains.
    a_k, b_k : float
        Stiffness map gains.
    nrmse_q, nrmse_k : float
        Evaluation NRMSE (fraction) of each map on the odd-numbered trials; NaN when the model
        was not identified.
    """

    a_q: float
    b_q: float
    a_k: float
    b_k: float
    nrmse_q: float = math.nan
    nrmse_k: float = math.nan

    def __post_init__(self) -> None:
        for name in ("a_q", "b_q", "a_k", "b_k"):
            check_float(name, getattr(self, name))

    @overload
    def q_s(self, fds: float, edc: float) -> float: ...
    @overload
    def q_s(self, fds: ArrayLike, edc: ArrayLike) -> NDArray[np.float64]: ...
    def q_s(self, fds: ArrayLike, edc: ArrayLike) -> float | NDArray[np.float64]:
        """Postural reference (see :func:`postural_reference`)."""
        return postural_reference(fds, edc, self.a_q, self.b_q)

    @overload
    def K_s(self, fds: float, edc: float) -> float: ...
    @overload
    def K_s(self, fds: ArrayLike, edc: ArrayLike) -> NDArray[np.float64]: ...
    def K_s(self, fds: ArrayLike, edc: ArrayLike) -> float | NDArray[np.float64]:
        """Stiffness reference (see :func:`stiffness_reference`)."""
        return stiffness_reference(fds, edc, self.a_k, self.b_k)


def nrmse(predicted: ArrayLike, reference: ArrayLike) -> float:
    """Root-mean-square error normalised by the range of the reference.

    Parameters
    ----------
    predicted, reference : array_like, same shape
        Model output and reference, same units.

    Returns
    -------
    float
        ``sqrt(mean((predicted - reference)^2)) / (max(reference) - min(reference))``
        (fraction).

    Raises
    ------
    DataError
        Shapes differ, no samples, non-finite values or a constant reference (zero range).
    """
    p, r = _array("predicted", predicted), _array("reference", reference)
    if p.shape != r.shape or r.size == 0:
        raise DataError(
            f"predicted, reference: expected two non-empty arrays of the same shape, got "
            f"{p.shape} and {r.shape}"
        )
    span = float(r.max() - r.min())
    if span <= 0:
        raise DataError(
            "reference: expected a reference that varies (range > 0), got a constant; "
            "pool trials with different references before computing the NRMSE"
        )
    return float(np.sqrt(np.mean((p - r) ** 2)) / span)


def _trials(
    envelopes: Sequence[ArrayLike], references: Sequence[ArrayLike], what: str
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    if len(envelopes) != len(references):
        raise DataError(
            f"{what}: expected as many reference arrays as envelope arrays, got "
            f"{len(envelopes)} and {len(references)}"
        )
    if len(envelopes) < 2:
        raise DataError(
            f"{what}: expected at least 2 trials (even-numbered ones identify, odd-numbered ones "
            f"evaluate), got {len(envelopes)}; seed 004 records 20"
        )
    out = []
    for i, (env, ref) in enumerate(zip(envelopes, references, strict=True)):
        e = _array(f"{what} trial {i + 1} envelope", env)
        y = _array(f"{what} trial {i + 1} reference", ref)
        if e.ndim != 2 or e.shape[0] != 2 or e.shape[1] == 0:
            raise DataError(
                f"{what} trial {i + 1} envelope: expected shape (2, n_samples) with rows FDS, "
                f"EDC (normalised), got {e.shape}"
            )
        if y.shape == ():
            y = np.full(e.shape[1], float(y))
        if y.shape != (e.shape[1],):
            raise DataError(
                f"{what} trial {i + 1} reference: expected shape ({e.shape[1]},) or a scalar, "
                f"got {y.shape}"
            )
        out.append((e, y))
    return out


def _fit_map(
    envelopes: Sequence[ArrayLike],
    references: Sequence[ArrayLike],
    sign: float,
    what: str,
) -> MapFit:
    trials = _trials(envelopes, references, what)
    even = trials[1::2]  # trials 2, 4, ... numbered from 1
    odd = trials[0::2]  # trials 1, 3, ...

    def stack(
        ts: list[tuple[NDArray[np.float64], NDArray[np.float64]]],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        x = np.concatenate([e[0] + sign * e[1] for e, _ in ts])
        y = np.concatenate([r for _, r in ts])
        return x, y

    x, y = stack(even)
    x_test, y_test = stack(odd)
    if float(np.ptp(x)) <= 0 or float(np.ptp(y)) <= 0:
        raise DataError(
            f"{what}: expected identification trials whose EMG input and reference vary, got a "
            "constant; record trials over the whole posture / co-contraction range"
        )
    # Initial guess: a from the largest reference, b from the slope a b / 2 through the origin.
    a0 = 1.2 * float(np.max(np.abs(y)))
    slope = float(np.dot(x, y) / max(float(np.dot(x, x)), 1e-300))
    b0 = abs(2.0 * slope / a0)
    if not math.isfinite(b0) or b0 <= 0:
        b0 = 1.0
    a0 = math.copysign(a0, slope if slope != 0 else 1.0)

    def residual(p: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(p[0] * np.tanh(0.5 * p[1] * x) - y, dtype=np.float64)

    def jac(p: NDArray[np.float64]) -> NDArray[np.float64]:
        t = np.tanh(0.5 * p[1] * x)
        return np.column_stack([t, p[0] * 0.5 * x * (1.0 - t * t)])

    sol = least_squares(
        residual, np.array([a0, b0]), jac=jac, bounds=([-np.inf, 1e-9], [np.inf, np.inf])
    )
    a, b = float(sol.x[0]), float(sol.x[1])
    return MapFit(
        a=a,
        b=b,
        nrmse=nrmse(a * np.tanh(0.5 * b * x_test), y_test),
        nrmse_train=nrmse(a * np.tanh(0.5 * b * x), y),
        n_train=int(x.size),
        n_test=int(x_test.size),
    )


def fit_postural_map(envelopes: Sequence[ArrayLike], references: Sequence[ArrayLike]) -> MapFit:
    """Identify ``(a_q, b_q)`` of ``q_s`` (seed 004 §III) and evaluate it.

    Parameters
    ----------
    envelopes : sequence of array_like, each shape (2, n_samples_i)
        Normalised envelopes of the open/close trials, rows FDS and EDC, in trial order.
    references : sequence of array_like, each shape (n_samples_i,)
        Motor position reference of each trial (units of the resulting ``a_q``).

    Returns
    -------
    MapFit
        ``a = a_q``, ``b = b_q``; NRMSE on the odd-numbered trials.

    Raises
    ------
    DataError
        Fewer than 2 trials, mismatched lengths or shapes, non-finite values, or a constant
        reference / input.
    """
    return _fit_map(envelopes, references, -1.0, "postural")


def fit_stiffness_map(envelopes: Sequence[ArrayLike], references: Sequence[ArrayLike]) -> MapFit:
    """Identify ``(a_k, b_k)`` of ``K_s`` (seed 004 §III) and evaluate it.

    Parameters
    ----------
    envelopes : sequence of array_like, each shape (2, n_samples_i)
        Normalised envelopes of the co-contraction trials, rows FDS and EDC, in trial order.
    references : sequence of array_like, each shape (n_samples_i,) or scalar
        Stiffness reference of each trial (e.g. N m/rad); a scalar is held for the whole trial.

    Returns
    -------
    MapFit
        ``a = a_k``, ``b = b_k``; NRMSE on the odd-numbered trials.

    Raises
    ------
    DataError
        As :func:`fit_postural_map`.
    """
    return _fit_map(envelopes, references, +1.0, "stiffness")


def identify_teleimpedance(
    postural_envelopes: Sequence[ArrayLike],
    postural_references: Sequence[ArrayLike],
    stiffness_envelopes: Sequence[ArrayLike],
    stiffness_references: Sequence[ArrayLike],
) -> TeleimpedanceModel:
    """Identify both maps of seed 004 §III (even trials) and evaluate them (odd trials).

    Parameters
    ----------
    postural_envelopes, postural_references
        Open/close trials, see :func:`fit_postural_map`.
    stiffness_envelopes, stiffness_references
        Co-contraction trials, see :func:`fit_stiffness_map`.

    Returns
    -------
    TeleimpedanceModel
        Gains and evaluation NRMSE of both maps.

    Raises
    ------
    DataError
        As :func:`fit_postural_map`.
    """
    q = fit_postural_map(postural_envelopes, postural_references)
    k = fit_stiffness_map(stiffness_envelopes, stiffness_references)
    return TeleimpedanceModel(q.a, q.b, k.a, k.b, q.nrmse, k.nrmse)


# -- controller ------------------------------------------------------------------------------
class ControllerMode(StrEnum):
    """Outer-loop stiffness modes of seed 004 §VI."""

    STIFF = "stiff"
    COMPLIANT = "compliant"
    TELEIMPEDANCE = "teleimpedance"


class VariableStiffnessController:
    """Variable-stiffness position law of the SoftHand outer loop (seed 004 §V, Fig. 1).

    ``tau_ref = K (q_ref - q) - D q_dot`` on the motor side, with ``K`` by mode:
    ``"stiff"`` 40 N m/rad, ``"compliant"`` 10 N m/rad, ``"teleimpedance"``
    ``clip(stiffness_scale K_s, K_min, K_max)``.

    Parameters
    ----------
    mode : {"stiff", "compliant", "teleimpedance"} or ControllerMode
        Stiffness mode.
    K_min : float
        Lowest teleimpedance gain (N m/rad), default 10 (see the module docstring).
    K_max : float
        Highest teleimpedance gain (N m/rad), default 50 (seed 004 §VII-B).
    damping : float
        Velocity damping ``D`` (N m s/rad), default 0.
    stiffness_scale : float
        N m/rad per unit of ``K_s``: 1 when ``K_s`` is identified in N m/rad, ``K_max`` when it is
        a normalised stiffness (seed 004 Fig. 5c displays ``K_s`` normalised by 50 N m/rad).

    Raises
    ------
    DataError
        Unknown mode, non-finite values, negative stiffness or damping, ``K_min > K_max`` or
        non-positive ``K_max`` / ``stiffness_scale``.
    """

    def __init__(
        self,
        mode: ControllerMode | str,
        K_min: float = K_MIN_DEFAULT,
        K_max: float = K_MAX,
        *,
        damping: float = 0.0,
        stiffness_scale: float = 1.0,
    ) -> None:
        try:
            self._mode = ControllerMode(mode)
        except ValueError as exc:
            raise DataError(
                f"mode: expected one of {[m.value for m in ControllerMode]}, got {mode!r}"
            ) from exc
        k_min, k_max = check_float("K_min", K_min), check_float("K_max", K_max)
        d, s = check_float("damping", damping), check_float("stiffness_scale", stiffness_scale)
        if k_min < 0:
            raise DataError(f"K_min: expected a non-negative stiffness (N m/rad), got {k_min}")
        if k_max <= 0:
            raise DataError(f"K_max: expected a positive stiffness (N m/rad), got {k_max}")
        if k_min > k_max:
            raise DataError(
                f"K_min, K_max: expected K_min <= K_max, got {k_min} > {k_max} N m/rad; "
                "swap them or lower K_min"
            )
        if d < 0:
            raise DataError(f"damping: expected a non-negative damping (N m s/rad), got {d}")
        if s <= 0:
            raise DataError(f"stiffness_scale: expected a positive scale, got {s}")
        self._K_min, self._K_max, self._D, self._scale = k_min, k_max, d, s

    @property
    def mode(self) -> ControllerMode:
        """Stiffness mode."""
        return self._mode

    @property
    def K_min(self) -> float:
        """Lowest teleimpedance gain (N m/rad)."""
        return self._K_min

    @property
    def K_max(self) -> float:
        """Highest teleimpedance gain (N m/rad)."""
        return self._K_max

    @property
    def damping(self) -> float:
        """Velocity damping (N m s/rad)."""
        return self._D

    def __repr__(self) -> str:
        return (
            f"VariableStiffnessController({self._mode.value!r}, K_min={self._K_min:g}, "
            f"K_max={self._K_max:g}, damping={self._D:g}, stiffness_scale={self._scale:g})"
        )

    @overload
    def gain(self, K_s: float | None = None) -> float: ...
    @overload
    def gain(self, K_s: ArrayLike) -> NDArray[np.float64]: ...
    def gain(self, K_s: ArrayLike | None = None) -> float | NDArray[np.float64]:
        """Stiffness gain ``K`` (N m/rad, motor side).

        Parameters
        ----------
        K_s : float or array_like, optional
            Stiffness synergy reference (units of ``K_s``, see ``stiffness_scale``); required in
            teleimpedance mode, ignored in the fixed modes.

        Returns
        -------
        float or ndarray
            40 (stiff), 10 (compliant) or ``clip(stiffness_scale K_s, K_min, K_max)``; an array
            of ``K_s`` gives an array.

        Raises
        ------
        DataError
            Teleimpedance without ``K_s``, or non-finite ``K_s``.
        """
        if self._mode is ControllerMode.STIFF:
            k = STIFF_STIFFNESS
        elif self._mode is ControllerMode.COMPLIANT:
            k = COMPLIANT_STIFFNESS
        else:
            if K_s is None:
                raise DataError(
                    "K_s: teleimpedance mode needs the stiffness synergy reference K_s, got None; "
                    "pass K_s = TeleimpedanceModel.K_s(fds, edc) or use mode 'stiff'/'compliant'"
                )
            ks = _array("K_s", K_s)
            return _out(np.clip(self._scale * ks, self._K_min, self._K_max))
        if K_s is None:
            return k
        shape = np.shape(K_s)
        return k if shape == () else np.full(shape, k)

    @overload
    def torque(self, q_ref: float, q: float, q_dot: float, K_s: float | None = None) -> float: ...
    @overload
    def torque(
        self, q_ref: ArrayLike, q: ArrayLike, q_dot: ArrayLike, K_s: ArrayLike | None = None
    ) -> NDArray[np.float64]: ...
    def torque(
        self, q_ref: ArrayLike, q: ArrayLike, q_dot: ArrayLike, K_s: ArrayLike | None = None
    ) -> float | NDArray[np.float64]:
        """Motor torque reference ``K (q_ref - q) - D q_dot`` (N m, motor side).

        Parameters
        ----------
        q_ref, q : float or array_like
            Motor position reference and measured motor angle (rad).
        q_dot : float or array_like
            Motor velocity (rad/s).
        K_s : float or array_like, optional
            Stiffness synergy reference (teleimpedance mode).

        Returns
        -------
        float or ndarray
            Torque reference (N m), broadcast over the inputs.

        Raises
        ------
        DataError
            Non-finite inputs, shapes that do not broadcast, or a missing ``K_s`` in
            teleimpedance mode.
        """
        qr, qq, qd = _array("q_ref", q_ref), _array("q", q), _array("q_dot", q_dot)
        k = np.asarray(self.gain(K_s), dtype=np.float64)
        try:
            tau = k * (qr - qq) - self._D * qd
        except ValueError as exc:
            raise DataError(
                f"q_ref, q, q_dot, K_s: expected shapes that broadcast, got {qr.shape}, "
                f"{qq.shape}, {qd.shape}, {k.shape}"
            ) from exc
        return _out(np.asarray(tau, dtype=np.float64))

    @overload
    def current(
        self, q_ref: float, q: float, q_dot: float, K_s: float | None = None, *, K_tn: float
    ) -> float: ...
    @overload
    def current(
        self,
        q_ref: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        K_s: ArrayLike | None = None,
        *,
        K_tn: float,
    ) -> NDArray[np.float64]: ...
    def current(
        self,
        q_ref: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        K_s: ArrayLike | None = None,
        *,
        K_tn: float,
    ) -> float | NDArray[np.float64]:
        """Motor current reference ``I_ref = tau_ref / K_tn`` (A), before ``I_dist`` is added.

        Parameters
        ----------
        q_ref, q, q_dot, K_s
            As :meth:`torque`.
        K_tn : float
            Motor torque constant (N m/A), positive.

        Returns
        -------
        float or ndarray
            Current reference (A).

        Raises
        ------
        DataError
            As :meth:`torque`, or a non-positive ``K_tn``.
        """
        kt = check_float("K_tn", K_tn)
        if kt <= 0:
            raise DataError(f"K_tn: expected a positive torque constant (N m/A), got {kt}")
        tau = np.asarray(self.torque(q_ref, q, q_dot, K_s), dtype=np.float64)
        return _out(tau / kt)


# -- vibrotactile feedback -------------------------------------------------------------------
class VibrotactileMap:
    """Interaction torque to vibration-motor voltage (seed 004 §V-VI).

    ``v = v_min + (v_max - v_min) clip((|tau_int| - deadband) / (tau_max - deadband), 0, 1)``:
    ``v_min`` up to the deadband, linear up to ``tau_max``, ``v_max`` beyond. The magnitude of
    the torque is used (a vibration has no sign). Set ``v_min = 0`` for a motor that is off
    without contact.

    Parameters
    ----------
    tau_max : float
        Interaction torque (N m, motor side) that gives ``v_max``; positive.
    v_min, v_max : float
        Voltage range of the vibration motor (V), ``v_min < v_max``.
    deadband : float
        Torque magnitude (N m) below which the output stays at ``v_min`` (observer noise);
        ``0 <= deadband < tau_max``.

    Raises
    ------
    DataError
        Non-finite values, ``tau_max <= 0``, ``v_min >= v_max`` or a deadband outside
        ``[0, tau_max)``.
    """

    def __init__(
        self, tau_max: float, v_min: float, v_max: float, *, deadband: float = 0.0
    ) -> None:
        t, lo, hi = (
            check_float("tau_max", tau_max),
            check_float("v_min", v_min),
            check_float("v_max", v_max),
        )
        db = check_float("deadband", deadband)
        if t <= 0:
            raise DataError(f"tau_max: expected a positive torque (N m), got {t}")
        if lo >= hi:
            raise DataError(
                f"v_min, v_max: expected v_min < v_max (V), got {lo} >= {hi}; "
                "give the vibration motor's input voltage range"
            )
        if not 0 <= db < t:
            raise DataError(f"deadband: expected 0 <= deadband < tau_max = {t} N m, got {db}")
        self.tau_max, self.v_min, self.v_max, self.deadband = t, lo, hi, db

    def __repr__(self) -> str:
        return (
            f"VibrotactileMap(tau_max={self.tau_max:g}, v_min={self.v_min:g}, "
            f"v_max={self.v_max:g}, deadband={self.deadband:g})"
        )

    @overload
    def __call__(self, tau_int: float) -> float: ...
    @overload
    def __call__(self, tau_int: ArrayLike) -> NDArray[np.float64]: ...
    def __call__(self, tau_int: ArrayLike) -> float | NDArray[np.float64]:
        """Voltage (V) for the interaction torque ``tau_int`` (N m).

        Parameters
        ----------
        tau_int : float or array_like
            Observed interaction torque (N m, motor side).

        Returns
        -------
        float or ndarray
            Voltage in ``[v_min, v_max]`` (V).

        Raises
        ------
        DataError
            Non-finite torque.
        """
        tau = _array("tau_int", tau_int)
        s = np.clip((np.abs(tau) - self.deadband) / (self.tau_max - self.deadband), 0.0, 1.0)
        return _out(self.v_min + (self.v_max - self.v_min) * s)

    voltage = __call__
