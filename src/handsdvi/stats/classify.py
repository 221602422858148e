"""Classification of reach-to-grasp movements by object (seed 000 slide 42).

Slide 42: "tasks classification from continuous movements while grasping different objects".

A movement is a phase-normalised trajectory (:func:`~handsdvi.stats.datasets.phase_resample`)
projected on the first postural synergies of the training data (PCA,
:class:`~handsdvi.synergy.SynergyBasis`). One generative model is fitted per class and a movement
goes to the class of highest likelihood (maximum likelihood, equal priors):

* ``"hmm"``: a left-right Gaussian HMM per object (:mod:`handsdvi.stats.hmm`), which knows the
  order of the reach's phases;
* ``"gmm"``: a Gaussian mixture per object over the frames (:mod:`handsdvi.stats.gmm`), the
  bag-of-postures baseline that ignores their order (log-likelihood summed over the frames).

:func:`classify_loso` evaluates leave-one-subject-out: each subject in turn is held out, the
synergies and models are fitted on the others, and the held-out subject's movements are
classified. Each subject's recordings can first be centred on that subject's own mean posture
(``normalise="subject"``, label-free: a per-user calibration of the glove's offsets, which
differ between subjects far more than between objects).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handsdvi.errors import DataError
from handsdvi.stats.datasets import ReachSet, phase_resample
from handsdvi.stats.gmm import GaussianMixture, check_samples, fit_gmm
from handsdvi.stats.hmm import GaussianHMM, fit_hmm
from handsdvi.synergy import SynergyBasis

__all__ = [
    "ClassificationResult",
    "SequenceClassifier",
    "center_by_subject",
    "classify_loso",
    "fit_sequence_classifier",
]

FloatArray = NDArray[np.float64]
Method = Literal["hmm", "gmm"]
Progress = Callable[[int, int], None]


@dataclass(frozen=True, eq=False)
class SequenceClassifier:
    """Per-class generative models in a synergy space (a frozen value).

    Attributes
    ----------
    basis : SynergyBasis
        The d synergies the sequences are projected on (fitted on the training frames).
    models : tuple of GaussianHMM or GaussianMixture
        One per class, in class order.
    method : {"hmm", "gmm"}
    """

    basis: SynergyBasis
    models: tuple[GaussianHMM | GaussianMixture, ...]
    method: Method

    @property
    def n_classes(self) -> int:
        """Number of classes C."""
        return len(self.models)

    def log_likelihoods(self, seq: ArrayLike) -> FloatArray:
        """Log-likelihood of one (T, n) joint-space sequence under each class, shape (C,)."""
        Z = self.basis.project(check_samples(seq, "seq"))  # (T, d)
        out = np.empty(self.n_classes)
        for c, m in enumerate(self.models):
            if isinstance(m, GaussianHMM):
                out[c] = m.score(Z)
            else:
                out[c] = float(np.sum(m.score_samples(Z)))
        return out

    def predict(self, sequences: Sequence[ArrayLike]) -> NDArray[np.int64]:
        """The most likely class of each sequence, shape (M,)."""
        return np.array([int(np.argmax(self.log_likelihoods(s))) for s in sequences])


def fit_sequence_classifier(
    sequences: Sequence[ArrayLike],
    labels: ArrayLike,
    n_classes: int,
    *,
    method: Method = "hmm",
    n_dims: int = 6,
    n_states: int = 5,
    n_components: int = 3,
    max_iter: int = 20,
    reg: float = 1e-2,
    seed: int = 0,
) -> SequenceClassifier:
    """Fit one HMM (or GMM) per class on sequences projected on ``n_dims`` synergies.

    Parameters
    ----------
    sequences : sequence of array_like, each shape (T_i, n)
        Training movements (joint space, rad).
    labels : array_like of int, shape (M,)
        Class of each, in ``0 .. n_classes - 1``.
    n_classes : int
        Number of classes C; every class needs at least one sequence.
    method : {"hmm", "gmm"}
        Left-right HMM with ``n_states`` states, or a frame GMM of ``n_components``.
    n_dims : int
        Synergies kept (1 .. n).
    n_states, n_components : int
        Model sizes.
    max_iter : int
        EM / Baum-Welch iterations.
    reg : float
        Covariance regularisation (rad squared).
    seed : int
        Seed of the GMM starts.

    Returns
    -------
    SequenceClassifier

    Raises
    ------
    DataError
        Fewer sequences than classes, a class without sequences, labels out of range, or
        sequences of different widths.
    """
    seqs = [check_samples(s, f"sequences[{i}]") for i, s in enumerate(sequences)]
    y = np.asarray(labels)
    if isinstance(n_classes, bool) or not isinstance(n_classes, int | np.integer) or n_classes < 2:
        raise DataError(f"n_classes: expected an integer >= 2, got {n_classes!r}")
    if y.shape != (len(seqs),) or not np.issubdtype(y.dtype, np.integer):
        raise DataError(
            f"labels: expected {len(seqs)} integer class labels (one per sequence), got shape "
            f"{y.shape} of {y.dtype}"
        )
    if len(seqs) < n_classes:
        raise DataError(
            f"sequences: expected at least as many samples as classes ({n_classes}), got "
            f"{len(seqs)}; every class needs training movements"
        )
    if y.size and (y.min() < 0 or y.max() >= n_classes):
        raise DataError(f"labels: expected values in 0..{n_classes - 1}, got {y.min()}..{y.max()}")
    missing = [c for c in range(n_classes) if not np.any(y == c)]
    if missing:
        raise DataError(
            f"labels: class(es) {missing} have no training sequence; expected at least one per "
            "class; record them or drop the class"
        )
    widths = {s.shape[1] for s in seqs}
    if len(widths) != 1:
        raise DataError(f"sequences: expected one width, got widths {sorted(widths)}")
    if method not in ("hmm", "gmm"):
        raise DataError(f"method: expected 'hmm' or 'gmm', got {method!r}")
    n = widths.pop()
    if isinstance(n_dims, bool) or not isinstance(n_dims, int | np.integer) or not 1 <= n_dims <= n:
        raise DataError(f"n_dims: expected 1..{n} synergies, got {n_dims!r}")
    basis = SynergyBasis.fit(np.concatenate(seqs), int(n_dims))
    Z = [basis.project(s) for s in seqs]
    models: list[GaussianHMM | GaussianMixture] = []
    for c in range(n_classes):
        mine = [Z[i] for i in np.flatnonzero(y == c)]
        if method == "hmm":
            models.append(fit_hmm(mine, n_states, reg=reg, max_iter=max_iter, seed=seed))
        else:
            models.append(
                fit_gmm(np.concatenate(mine), n_components, reg=reg, max_iter=max_iter, seed=seed)
            )
    return SequenceClassifier(basis, tuple(models), method)


@dataclass(frozen=True, eq=False)
class ClassificationResult:
    """Leave-one-subject-out classification of movements.

    Attributes
    ----------
    method : {"hmm", "gmm"}
    classes : tuple of str
        Class (object) names.
    confusion : ndarray of int, shape (C, C)
        ``confusion[i, j]``: movements of class i classified as j, all folds summed.
    subjects : tuple of int
        The held-out subject of each fold.
    fold_accuracy : ndarray, shape (n_folds,)
        Accuracy on each held-out subject.
    truth, predicted : ndarray of int, shape (M,)
        Per movement, in the order of the data set.
    """

    method: str
    classes: tuple[str, ...]
    confusion: NDArray[np.int64]
    subjects: tuple[int, ...]
    fold_accuracy: FloatArray
    truth: NDArray[np.int64]
    predicted: NDArray[np.int64]

    @property
    def accuracy(self) -> float:
        """Fraction of all held-out movements classified correctly."""
        return float(np.trace(self.confusion) / max(int(self.confusion.sum()), 1))

    @property
    def accuracy_std(self) -> float:
        """Standard deviation of the per-fold accuracies (the spread across subjects)."""
        return float(np.std(self.fold_accuracy))

    @property
    def chance(self) -> float:
        """Accuracy of always answering the most frequent class (1 / C when balanced)."""
        counts = self.confusion.sum(axis=1)
        return float(counts.max() / max(int(counts.sum()), 1))


def center_by_subject(sequences: Sequence[FloatArray], subjects: ArrayLike) -> list[FloatArray]:
    """Subtract each subject's mean posture (over all its sequences) from its sequences.

    Label-free: it uses neither the object nor any other subject, as a per-user calibration of
    the glove's offsets would.

    Parameters
    ----------
    sequences : sequence of ndarray, each shape (T_i, n)
    subjects : array_like, shape (M,)
        The subject of each sequence.

    Returns
    -------
    list of ndarray
        The centred sequences (new arrays).
    """
    subj = np.asarray(subjects)
    out = [np.array(s, dtype=np.float64) for s in sequences]
    for s in np.unique(subj):
        idx = np.flatnonzero(subj == s)
        mean = np.mean([out[i].mean(axis=0) for i in idx], axis=0)
        for i in idx:
            out[i] -= mean
    return out


def classify_loso(
    reaches: ReachSet,
    *,
    method: Method = "hmm",
    n_points: int = 40,
    n_dims: int = 6,
    n_states: int = 5,
    n_components: int = 3,
    max_iter: int = 20,
    reg: float = 1e-2,
    normalise: Literal["subject", "none"] = "subject",
    seed: int = 0,
    progress: Progress | None = None,
) -> ClassificationResult:
    """Leave-one-subject-out classification of a data set's movements by object.

    Parameters
    ----------
    reaches : ReachSet
        The trials (at least 2 subjects).
    method : {"hmm", "gmm"}
        See :func:`fit_sequence_classifier`.
    n_points : int
        Phase grid per movement (:func:`~handsdvi.stats.datasets.phase_resample`).
    n_dims, n_states, n_components, max_iter, reg, seed
        See :func:`fit_sequence_classifier`.
    normalise : {"subject", "none"}
        Centre each subject on its own mean posture (:func:`center_by_subject`), or not.
    progress : callable(done, total), optional
        Called after each fold.

    Returns
    -------
    ClassificationResult

    Raises
    ------
    DataError
        Fewer than 2 subjects, a class missing from a training fold, or bad parameters.
    """
    subjects = np.array([tr.subject for tr in reaches.trials])
    folds = reaches.subjects
    if len(folds) < 2:
        raise DataError(
            f"leave-one-subject-out needs at least 2 subjects, got {len(folds)}; give a data set "
            "of several subjects"
        )
    if normalise not in ("subject", "none"):
        raise DataError(f"normalise: expected 'subject' or 'none', got {normalise!r}")
    seqs = [phase_resample(tr.t, tr.X, n_points) for tr in reaches.trials]
    if normalise == "subject":
        seqs = center_by_subject(seqs, subjects)
    y = reaches.labels
    C = len(reaches.objects)
    confusion = np.zeros((C, C), dtype=np.int64)
    predicted = np.full(y.shape, -1, dtype=np.int64)
    fold_acc = np.empty(len(folds))
    for f, s in enumerate(folds):
        train = np.flatnonzero(subjects != s)
        test = np.flatnonzero(subjects == s)
        clf = fit_sequence_classifier(
            [seqs[i] for i in train],
            y[train],
            C,
            method=method,
            n_dims=n_dims,
            n_states=n_states,
            n_components=n_components,
            max_iter=max_iter,
            reg=reg,
            seed=seed,
        )
        pred = clf.predict([seqs[i] for i in test])
        predicted[test] = pred
        np.add.at(confusion, (y[test], pred), 1)
        fold_acc[f] = float(np.mean(pred == y[test]))
        if progress is not None:
            progress(f + 1, len(folds))
    return ClassificationResult(
        method, reaches.objects, confusion, folds, fold_acc, y.copy(), predicted
    )
