"""Surface-EMG processing for myoelectric teleimpedance (seed 004 §III, §VI).

Seed 004 §VI: the EMG is band-pass filtered in 20-450 Hz, sampled at 2 kHz, full-wave rectified,
and its envelope ("which approximately corresponds to muscle activity") is extracted by a
low-pass filter; the envelope is normalised by a 5 s maximal co-contraction recorded each time the
system starts, and the normalised FDS and EDC envelopes feed the single-neuron maps of §III
(:mod:`handsdvi.control.teleimpedance`).

Array convention
----------------
EMG arrays are ``(n_channels, n_samples)``: one row per electrode, time along the last axis (for
the seed's two channels, row 0 is FDS and row 1 is EDC). A 1-D array ``(n_samples,)`` is accepted
as a single channel and the result is 1-D again. Values are in the amplifier's units (volts);
the envelope has the same units, the normalised envelope is dimensionless.

Filters
-------
Band-pass
    Butterworth, order ``band_order`` (default 4, i.e. 8 poles), 20-450 Hz, as second-order
    sections.
Envelope
    Butterworth low-pass of order ``envelope_order`` (default 2) at ``envelope_cutoff`` (default
    3 Hz) on the full-wave rectified band-passed signal. 2-5 Hz is the usual range for a
    posture/stiffness command: lower cut-offs smooth more and lag more. Seed 004 used a
    non-causal linear-phase FIR of unstated length; here the offline path is zero-phase instead.

Two realisations of the same filters:

Offline (:meth:`EMGPipeline.bandpass`, :meth:`EMGPipeline.envelope`)
    zero-phase, ``scipy.signal.sosfiltfilt`` (forward-backward: the magnitude response is
    squared, there is no delay). Used for identification (seed 004 §III).
Online (:class:`OnlineEMGEnvelope`)
    causal, the same second-order sections run forward once with carried state, block by block
    (``scipy.signal.sosfilt`` with ``zi``) or sample by sample (hand-written transposed direct
    form II biquads on preallocated buffers: no array allocation per sample). Both equal
    ``sosfilt(sos_envelope, abs(sosfilt(sos_band, x)))`` of the whole signal.

Delay of the causal path
    The envelope lags the muscle activity by the group delay of the low-pass in the envelope
    band plus that of the band-pass at the EMG's carrier frequencies. With the defaults at 2 kHz:
    low-pass 75.0 ms at 0 Hz, 77.1 ms at 0.5 Hz, 82.3 ms at 1 Hz (``sqrt(2) / (2 pi f_c)`` at 0
    Hz for the order-2 Butterworth); band-pass 4.5 ms at 50 Hz, 1.7 ms at 100 Hz, 1.1 ms at
    200 Hz. Altogether about 77-85 ms for postural commands slower than 1 Hz.
    :meth:`EMGPipeline.group_delay` computes these numbers; the tests check them.

Normalisation
-------------
:meth:`EMGPipeline.calibrate` / :meth:`EMGNormaliser.from_envelope`: per channel, the reference
level is the 99th percentile (default; the maximum is one noisy sample, a high percentile is
robust to it) of the zero-phase envelope of a maximal co-contraction recording at least 5 s long
(seed 004 §VI). :meth:`EMGNormaliser.normalise` divides by it and clips negative values (filter
undershoot) to 0, so that the result lies in ``[0, ~1]``; values slightly above 1 are kept.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from handsdvi._checks import check_float
from handsdvi.errors import DataError

__all__ = [
    "DEFAULT_FS",
    "EMGNormaliser",
    "EMGPipeline",
    "OnlineEMGEnvelope",
    "rectify",
]

DEFAULT_FS = 2000.0
"""EMG sampling rate of seed 004 §VI (Hz)."""

Stage = Literal["band", "envelope"]


def _as_signal(x: ArrayLike, name: str) -> NDArray[np.float64]:
    """Validate an EMG-like array: real, finite, 1-D or 2-D ``(n_channels, n_samples)``."""
    a = np.asarray(x)
    if a.dtype.kind not in "iuf":
        raise DataError(
            f"{name}: expected a real numeric array, got dtype {a.dtype}; "
            "pass floats (volts) shaped (n_channels, n_samples)"
        )
    a = np.asarray(a, dtype=np.float64)
    if a.ndim not in (1, 2):
        raise DataError(
            f"{name}: expected shape (n_channels, n_samples) or (n_samples,), got {a.shape}; "
            "time runs along the last axis"
        )
    if a.shape[-1] == 0 or (a.ndim == 2 and a.shape[0] == 0):
        raise DataError(f"{name}: expected at least one channel and one sample, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.count_nonzero(~np.isfinite(a)))
        raise DataError(
            f"{name}: expected finite values, got {bad} NaN/inf sample(s); "
            "drop or interpolate them before filtering"
        )
    return a


def rectify(x: ArrayLike) -> NDArray[np.float64]:
    """Full-wave rectification ``|x|`` (seed 004 §VI).

    Parameters
    ----------
    x : array_like, shape (n_channels, n_samples) or (n_samples,)
        Band-passed EMG (V).

    Returns
    -------
    ndarray, same shape
        ``|x|`` (V).

    Raises
    ------
    DataError
        Non-numeric, non-finite or wrongly shaped input.
    """
    return np.abs(_as_signal(x, "x"))


class EMGPipeline:
    """Band-pass, rectification and envelope of surface EMG (seed 004 §VI).

    Parameters
    ----------
    fs : float
        Sampling rate (Hz); seed 004: 2000. Must exceed twice the upper band edge (900 Hz for the
        default band).
    band : (float, float)
        Band-pass edges (Hz), default ``(20, 450)`` (seed 004 §VI).
    band_order : int
        Butterworth order of the band-pass prototype (the band-pass has twice as many poles).
    envelope_cutoff : float
        Envelope low-pass cut-off (Hz), default 3; must lie below the lower band edge.
    envelope_order : int
        Butterworth order of the envelope low-pass.

    Raises
    ------
    DataError
        Non-finite or non-positive rates, ``fs <= 2 band[1]``, ``band[0] >= band[1]``, a cut-off
        outside ``(0, band[0])`` or an order below 1.

    Notes
    -----
    See the module docstring for the filters, their two realisations and the delays.
    """

    def __init__(
        self,
        fs: float = DEFAULT_FS,
        *,
        band: tuple[float, float] = (20.0, 450.0),
        band_order: int = 4,
        envelope_cutoff: float = 3.0,
        envelope_order: int = 2,
    ) -> None:
        fs = check_float("fs", fs)
        lo, hi = (check_float("band[0]", band[0]), check_float("band[1]", band[1]))
        fc = check_float("envelope_cutoff", envelope_cutoff)
        if fs <= 0:
            raise DataError(f"fs: expected a positive sampling rate (Hz), got {fs}")
        if not 0 < lo < hi:
            raise DataError(
                f"band: expected 0 < low < high (Hz), got ({lo}, {hi}); seed 004 uses (20, 450)"
            )
        if fs <= 2 * hi:
            raise DataError(
                f"fs: expected a sampling rate above 2 x {hi:g} Hz = {2 * hi:g} Hz (Nyquist of the "
                f"band-pass upper edge), got {fs:g} Hz; resample (seed 004 samples at 2 kHz) or "
                "lower band[1]"
            )
        if not 0 < fc < lo:
            raise DataError(
                f"envelope_cutoff: expected a cut-off in (0, {lo:g}) Hz, below the band-pass lower "
                f"edge, got {fc:g} Hz; 2-5 Hz is usual"
            )
        for name, order in (("band_order", band_order), ("envelope_order", envelope_order)):
            if not isinstance(order, int | np.integer) or isinstance(order, bool) or order < 1:
                raise DataError(f"{name}: expected an integer >= 1, got {order!r}")
        self._fs = fs
        self._band = (lo, hi)
        self._envelope_cutoff = fc
        self._band_order = int(band_order)
        self._envelope_order = int(envelope_order)
        sos_b = signal.butter(self._band_order, [lo, hi], btype="bandpass", output="sos", fs=fs)
        sos_e = signal.butter(self._envelope_order, fc, btype="lowpass", output="sos", fs=fs)
        self._sos_band = np.ascontiguousarray(sos_b, dtype=np.float64)
        self._sos_envelope = np.ascontiguousarray(sos_e, dtype=np.float64)

    # -- read-only description -------------------------------------------------------------
    @property
    def fs(self) -> float:
        """Sampling rate (Hz)."""
        return self._fs

    @property
    def band(self) -> tuple[float, float]:
        """Band-pass edges (Hz)."""
        return self._band

    @property
    def envelope_cutoff(self) -> float:
        """Envelope low-pass cut-off (Hz)."""
        return self._envelope_cutoff

    @property
    def sos_band(self) -> NDArray[np.float64]:
        """Band-pass second-order sections, shape (band_order, 6) (a copy)."""
        return self._sos_band.copy()

    @property
    def sos_envelope(self) -> NDArray[np.float64]:
        """Envelope low-pass second-order sections, shape (ceil(order/2), 6) (a copy)."""
        return self._sos_envelope.copy()

    def __repr__(self) -> str:
        return (
            f"EMGPipeline(fs={self._fs:g}, band={self._band}, band_order={self._band_order}, "
            f"envelope_cutoff={self._envelope_cutoff:g}, envelope_order={self._envelope_order})"
        )

    # -- offline, zero-phase ------------------------------------------------------------------
    def _min_samples(self) -> int:
        sos = self._sos_band
        n_zero = min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
        return 3 * (2 * len(sos) + 1 - n_zero) + 1  # sosfiltfilt's default padlen + 1

    def _checked(self, emg: ArrayLike, name: str) -> NDArray[np.float64]:
        x = _as_signal(emg, name)
        need = self._min_samples()
        if x.shape[-1] < need:
            raise DataError(
                f"{name}: expected at least {need} samples for zero-phase filtering, got "
                f"{x.shape[-1]}; record longer or use OnlineEMGEnvelope"
            )
        return x

    def bandpass(self, emg: ArrayLike) -> NDArray[np.float64]:
        """Zero-phase band-pass (``sosfiltfilt``, odd padding).

        Parameters
        ----------
        emg : array_like, shape (n_channels, n_samples) or (n_samples,)
            Raw EMG (V) sampled at :attr:`fs`.

        Returns
        -------
        ndarray, same shape
            Band-passed EMG (V).

        Raises
        ------
        DataError
            Wrong shape, non-finite values, or fewer samples than the filter's padding needs.
        """
        x = self._checked(emg, "emg")
        return np.asarray(signal.sosfiltfilt(self._sos_band, x, axis=-1), dtype=np.float64)

    def envelope(self, emg: ArrayLike) -> NDArray[np.float64]:
        """Offline envelope: zero-phase band-pass, full-wave rectification, zero-phase low-pass.

        The low-pass pads with the even reflection of the rectified signal over
        ``min(n - 1, ceil(fs / envelope_cutoff))`` samples (about one period of the cut-off),
        which keeps the ends at the local mean level instead of the odd reflection of a noisy
        end sample.

        Parameters
        ----------
        emg : array_like, shape (n_channels, n_samples) or (n_samples,)
            Raw EMG (V) sampled at :attr:`fs`.

        Returns
        -------
        ndarray, same shape
            Envelope (V); no delay with respect to the activation.

        Raises
        ------
        DataError
            Wrong shape, non-finite values, or too few samples (see :meth:`bandpass`).
        """
        r = np.abs(self.bandpass(emg))
        n = r.shape[-1]
        padlen = min(n - 1, math.ceil(self._fs / self._envelope_cutoff))
        env = signal.sosfiltfilt(self._sos_envelope, r, axis=-1, padtype="even", padlen=padlen)
        return np.asarray(env, dtype=np.float64)

    def causal_envelope(self, emg: ArrayLike) -> NDArray[np.float64]:
        """Causal envelope of a whole recording, from rest (zero initial state).

        Equal to what :class:`OnlineEMGEnvelope` returns when fed the same samples.

        Parameters
        ----------
        emg : array_like, shape (n_channels, n_samples) or (n_samples,)
            Raw EMG (V).

        Returns
        -------
        ndarray, same shape
            ``sosfilt(sos_envelope, |sosfilt(sos_band, emg)|)`` (V), delayed as documented.

        Raises
        ------
        DataError
            Wrong shape or non-finite values.
        """
        x = _as_signal(emg, "emg")
        y = np.abs(signal.sosfilt(self._sos_band, x, axis=-1))
        return np.asarray(signal.sosfilt(self._sos_envelope, y, axis=-1), dtype=np.float64)

    def online(self, n_channels: int = 2) -> OnlineEMGEnvelope:
        """A causal, stateful envelope processor with these filters (see the class)."""
        return OnlineEMGEnvelope(self, n_channels)

    # -- delay -------------------------------------------------------------------------------
    def group_delay(self, f_hz: ArrayLike, stage: Stage = "envelope") -> NDArray[np.float64]:
        """Group delay of the causal filters (s).

        Parameters
        ----------
        f_hz : array_like, shape (n,) or scalar
            Frequencies (Hz), in ``[0, fs/2)``; for ``"band"`` strictly inside the pass-band
            region away from the zeros at 0 Hz and ``fs/2``.
        stage : {"envelope", "band"}
            ``"envelope"``: the low-pass, evaluated at the modulation (activation) frequencies;
            ``"band"``: the band-pass, evaluated at the EMG carrier frequencies.

        Returns
        -------
        ndarray, shape (n,)
            Group delay (s), sum over the second-order sections.

        Raises
        ------
        DataError
            Unknown stage, or frequencies outside ``[0, fs/2)`` (``(0, fs/2)`` for the band).
        """
        f = np.atleast_1d(np.asarray(f_hz, dtype=np.float64))
        if stage == "envelope":
            sos, ok = self._sos_envelope, bool(np.all((f >= 0) & (f < self._fs / 2)))
        elif stage == "band":
            sos, ok = self._sos_band, bool(np.all((f > 0) & (f < self._fs / 2)))
        else:
            raise DataError(f"stage: expected 'envelope' or 'band', got {stage!r}")
        if f.ndim != 1 or not ok:
            raise DataError(
                f"f_hz: expected frequencies in [0, {self._fs / 2:g}) Hz (excluding 0 for the "
                f"band-pass), got {f_hz!r}"
            )
        total = np.zeros_like(f)
        for sec in sos:
            _, gd = signal.group_delay((sec[:3], sec[3:]), w=f, fs=self._fs)
            total += gd
        return total / self._fs

    # -- normalisation -----------------------------------------------------------------------
    def calibrate(
        self,
        mvc_emg: ArrayLike,
        *,
        percentile: float = 99.0,
        min_duration_s: float = 5.0,
    ) -> EMGNormaliser:
        """Normaliser from a maximal co-contraction recording (seed 004 §VI).

        Parameters
        ----------
        mvc_emg : array_like, shape (n_channels, n_samples)
            Raw EMG (V) of a maximal co-contraction held at least ``min_duration_s``.
        percentile : float
            Percentile of the zero-phase envelope taken as the per-channel reference level
            (100 = maximum).
        min_duration_s : float
            Shortest accepted recording (s); seed 004 gives subjects 5 s.

        Returns
        -------
        EMGNormaliser
            Reference levels, one per channel (V).

        Raises
        ------
        DataError
            Recording shorter than ``min_duration_s``, a flat (constant) channel, or the
            conditions of :meth:`EMGNormaliser.from_envelope`.
        """
        x = _as_signal(mvc_emg, "mvc_emg")
        x2 = np.atleast_2d(x)
        _check_duration(x2.shape[-1], self._fs, min_duration_s)
        flat = np.flatnonzero(np.ptp(x2, axis=-1) == 0)
        if flat.size:
            raise DataError(
                f"mvc_emg: channel(s) {flat.tolist()} are flat (constant); expected EMG activity "
                "in every channel; check the electrodes and repeat the maximal co-contraction"
            )
        return EMGNormaliser.from_envelope(
            self.envelope(x2), self._fs, percentile=percentile, min_duration_s=min_duration_s
        )


def _check_duration(n: int, fs: float, min_duration_s: float) -> None:
    d = check_float("min_duration_s", min_duration_s)
    if d < 0:
        raise DataError(f"min_duration_s: expected a non-negative duration (s), got {d}")
    need = math.ceil(d * fs - 1e-9)
    if n < need:
        raise DataError(
            f"calibration recording: expected at least {d:g} s = {need} samples at {fs:g} Hz, "
            f"got {n} samples ({n / fs:.3g} s); record a longer maximal co-contraction"
        )


class EMGNormaliser:
    """Per-channel normalisation by a maximal co-contraction level (seed 004 §VI).

    Parameters
    ----------
    reference : array_like, shape (n_channels,)
        Envelope level (V) that maps to 1, one per channel; finite and positive.

    Raises
    ------
    DataError
        Wrong shape, non-finite or non-positive levels.
    """

    def __init__(self, reference: ArrayLike) -> None:
        ref = np.asarray(reference, dtype=np.float64)
        if ref.ndim != 1 or ref.size == 0:
            raise DataError(f"reference: expected shape (n_channels,), got {ref.shape}")
        if not np.all(np.isfinite(ref)) or np.any(ref <= 0):
            raise DataError(
                f"reference: expected finite positive levels (V), got {ref.tolist()}; "
                "calibrate from a maximal co-contraction"
            )
        self._ref = ref.copy()
        self._ref.setflags(write=False)
        self._ref_col = self._ref[:, None]

    @classmethod
    def from_envelope(
        cls,
        envelope: ArrayLike,
        fs: float,
        *,
        percentile: float = 99.0,
        min_duration_s: float = 5.0,
        flat_tol: float = 1e-12,
    ) -> EMGNormaliser:
        """Reference levels from the envelope of a maximal co-contraction.

        Parameters
        ----------
        envelope : array_like, shape (n_channels, n_samples)
            Envelope (V), e.g. :meth:`EMGPipeline.envelope` of the recording.
        fs : float
            Sampling rate (Hz).
        percentile : float
            Percentile in ``(0, 100]`` taken as the level (default 99; 100 = maximum).
        min_duration_s : float
            Shortest accepted recording (s), default 5 (seed 004 §VI).
        flat_tol : float
            A channel whose level is at most ``flat_tol`` (V), or whose envelope does not vary,
            is flat.

        Returns
        -------
        EMGNormaliser

        Raises
        ------
        DataError
            Wrong shape, non-finite values, a recording shorter than ``min_duration_s``, a bad
            percentile, or a flat channel.
        """
        env = np.atleast_2d(_as_signal(envelope, "envelope"))
        fs = check_float("fs", fs)
        if fs <= 0:
            raise DataError(f"fs: expected a positive sampling rate (Hz), got {fs}")
        p = check_float("percentile", percentile)
        if not 0 < p <= 100:
            raise DataError(f"percentile: expected a value in (0, 100], got {p}")
        _check_duration(env.shape[-1], fs, min_duration_s)
        level = np.percentile(env, p, axis=-1)
        flat = np.flatnonzero((level <= flat_tol) | (np.ptp(env, axis=-1) <= flat_tol))
        if flat.size:
            raise DataError(
                f"envelope: channel(s) {flat.tolist()} are flat (level "
                f"{level[flat].tolist()} V <= {flat_tol:g} V or constant); expected muscle "
                "activity in every channel; check the electrodes and repeat the calibration"
            )
        return cls(level)

    @property
    def reference(self) -> NDArray[np.float64]:
        """Per-channel reference levels (V), shape (n_channels,) (read-only)."""
        return self._ref

    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return int(self._ref.size)

    def __repr__(self) -> str:
        return f"EMGNormaliser(reference={self._ref.tolist()})"

    def normalise(
        self, envelope: ArrayLike, out: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """Divide by the reference level and clip below at 0.

        Parameters
        ----------
        envelope : array_like, shape (n_channels, n_samples) or (n_channels,)
            Envelope (V): a recording, or one online sample.
        out : ndarray, optional
            Output buffer of the same shape (may be ``envelope`` itself); with it, a float64
            ``(n_channels,)`` sample is normalised without allocating.

        Returns
        -------
        ndarray, same shape
            Normalised envelope (dimensionless), in ``[0, ~1]``.

        Raises
        ------
        DataError
            Wrong shape or channel count, or non-finite values.
        """
        e = np.asarray(envelope, dtype=np.float64)
        c = self._ref.size
        if e.ndim == 1 and e.shape[0] == c:
            ref = self._ref
        elif e.ndim == 2 and e.shape[0] == c:
            ref = self._ref_col
        else:
            raise DataError(
                f"envelope: expected shape ({c}, n_samples) or ({c},) for {c} channel(s), got "
                f"{e.shape}"
            )
        # A finite sum proves every value finite; only otherwise look at each value.
        if not math.isfinite(float(e.sum())) and not np.all(np.isfinite(e)):
            raise DataError("envelope: expected finite values, got NaN/inf")
        if out is None:
            out = np.empty_like(e)
        elif out.shape != e.shape:
            raise DataError(f"out: expected shape {e.shape}, got {out.shape}")
        np.divide(e, ref, out=out)
        np.maximum(out, 0.0, out=out)
        return out


class OnlineEMGEnvelope:
    """Causal EMG envelope with internal state, block by block or sample by sample.

    Band-pass (:attr:`EMGPipeline.sos_band`), full-wave rectification, low-pass
    (:attr:`EMGPipeline.sos_envelope`), each run once forward with carried state, starting from
    rest (zero state). The output equals
    ``sosfilt(sos_envelope, abs(sosfilt(sos_band, x)))`` of the concatenated input, whatever the
    split into blocks and single samples. It lags the activity by the delay given in the module
    docstring (about 77-85 ms with the defaults).

    Parameters
    ----------
    pipeline : EMGPipeline
        Filters and sampling rate.
    n_channels : int
        Number of channels (2 for FDS, EDC).

    Raises
    ------
    DataError
        ``n_channels < 1``.
    """

    def __init__(self, pipeline: EMGPipeline, n_channels: int = 2) -> None:
        if not isinstance(n_channels, int | np.integer) or isinstance(n_channels, bool):
            raise DataError(f"n_channels: expected an integer >= 1, got {n_channels!r}")
        if n_channels < 1:
            raise DataError(f"n_channels: expected an integer >= 1, got {n_channels}")
        self._pipeline = pipeline
        c = int(n_channels)
        self._c = c
        sb, se = pipeline.sos_band, pipeline.sos_envelope
        # State in scipy's sosfilt layout (n_sections, n_channels, 2): z[..., 0], z[..., 1] are the
        # two delay registers of each transposed direct form II section.
        self._zb = np.zeros((len(sb), c, 2))
        self._ze = np.zeros((len(se), c, 2))
        self._coef_b = [tuple(float(v) for v in row) for row in sb]
        self._coef_e = [tuple(float(v) for v in row) for row in se]
        self._views_b = [(self._zb[s, :, 0], self._zb[s, :, 1]) for s in range(len(sb))]
        self._views_e = [(self._ze[s, :, 0], self._ze[s, :, 1]) for s in range(len(se))]
        self._x = np.zeros(c)
        self._y = np.zeros(c)
        self._t = np.zeros(c)
        self._out = np.zeros(c)

    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return self._c

    @property
    def pipeline(self) -> EMGPipeline:
        """The filters' description."""
        return self._pipeline

    def reset(self) -> None:
        """Return to rest (zero filter state)."""
        self._zb.fill(0.0)
        self._ze.fill(0.0)

    def _cascade(
        self,
        coefs: list[tuple[float, ...]],
        views: list[tuple[NDArray[np.float64], NDArray[np.float64]]],
    ) -> None:
        """Run ``self._x`` through a biquad cascade; the result is left in ``self._x``."""
        x, y, t = self._x, self._y, self._t
        for (b0, b1, b2, _a0, a1, a2), (z0, z1) in zip(coefs, views, strict=True):
            # y = b0 x + z0;  z0 = b1 x - a1 y + z1;  z1 = b2 x - a2 y   (sosfilt's recursion)
            np.multiply(x, b0, out=y)
            y += z0
            np.multiply(x, b1, out=z0)
            np.multiply(y, a1, out=t)
            z0 -= t
            z0 += z1
            np.multiply(x, b2, out=z1)
            np.multiply(y, a2, out=t)
            z1 -= t
            np.copyto(x, y)

    def step(
        self, sample: ArrayLike, out: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """Process one sample of every channel.

        Parameters
        ----------
        sample : array_like, shape (n_channels,)
            Raw EMG (V) at the current instant.
        out : ndarray, shape (n_channels,), optional
            Where to write the envelope. Without it the result is written to, and returned as,
            an internal buffer that the next call overwrites (copy it to keep it). With a float64
            ``sample`` ndarray, no array is allocated.

        Returns
        -------
        ndarray, shape (n_channels,)
            Envelope (V) at the current instant.

        Raises
        ------
        DataError
            Wrong shape or non-finite values; the state is left unchanged.
        """
        x = self._x
        if out is None:
            out = self._out
        elif out.shape != x.shape:
            raise DataError(f"out: expected shape ({self._c},), got {out.shape}")
        if np.shape(sample) != x.shape:
            raise DataError(
                f"sample: expected shape ({self._c},) (one value per channel), got "
                f"{np.shape(sample)}"
            )
        try:
            np.copyto(x, sample, casting="same_kind")
        except TypeError as exc:
            raise DataError(f"sample: expected real numbers, got {sample!r}") from exc
        # A finite sum proves every value finite (no allocation); only otherwise look closer.
        if not math.isfinite(float(x.sum())) and not np.all(np.isfinite(x)):
            raise DataError(
                f"sample: expected finite values, got {x.tolist()}; skip or hold the last value"
            )
        self._cascade(self._coef_b, self._views_b)
        np.abs(x, out=x)
        self._cascade(self._coef_e, self._views_e)
        np.copyto(out, x)
        return out

    def process(self, block: ArrayLike) -> NDArray[np.float64]:
        """Process a block of samples (``scipy.signal.sosfilt`` with carried state).

        Parameters
        ----------
        block : array_like, shape (n_channels, n_samples)
            Raw EMG (V); a 1-D block is accepted for a single-channel processor.

        Returns
        -------
        ndarray, shape (n_channels, n_samples)
            Envelope (V), continuing from the previous call.

        Raises
        ------
        DataError
            Wrong shape or non-finite values; the state is left unchanged.
        """
        x = _as_signal(block, "block")
        if x.ndim == 1 and self._c == 1:
            x = x[None, :]
        if x.ndim != 2 or x.shape[0] != self._c:
            raise DataError(
                f"block: expected shape ({self._c}, n_samples), got {x.shape}; channels along "
                "the first axis"
            )
        p = self._pipeline
        y, zb = signal.sosfilt(p._sos_band, x, axis=-1, zi=self._zb)
        np.abs(y, out=y)
        e, ze = signal.sosfilt(p._sos_envelope, y, axis=-1, zi=self._ze)
        self._zb[...] = zb
        self._ze[...] = ze
        return np.asarray(e, dtype=np.float64)
