"""Statistical tools of seed 000 (slide 42) on recorded hand motion.

Classification of movements (HMM, GMM), task replication (GMR), linear and nonlinear dimension
reduction (PCA, kernel PCA with pre-images) and whole-hand posture reconstruction from a few
noisy sensors with a synergy prior (sensory synergies), evaluated leave-one-subject-out on the
West & Hogan recordings. Implemented on numpy and scipy only.
"""

from __future__ import annotations

from handsdvi.stats.classify import (
    ClassificationResult,
    SequenceClassifier,
    center_by_subject,
    classify_loso,
    fit_sequence_classifier,
)
from handsdvi.stats.datasets import (
    REACH_OBJECTS,
    PostureSet,
    ReachSet,
    ReachTrial,
    check_joint_names,
    load_postures,
    load_reaches,
    phase_resample,
)
from handsdvi.stats.gmm import GaussianMixture, check_samples, fit_gmm, kmeans_pp, log_gaussian
from handsdvi.stats.gmr import GMR, ReplicationResult, fit_gmr, replicate_loso
from handsdvi.stats.hmm import GaussianHMM, fit_hmm
from handsdvi.stats.kpca import KernelPCA, ReductionResult, compare_reduction, fit_kpca
from handsdvi.stats.reconstruct import (
    PostureEstimator,
    ReconstructionResult,
    SynergyPrior,
    evaluate_reconstruction,
    fit_regression,
    fit_synergy_prior,
    mean_fill,
    select_sensors,
)

__all__ = [
    "GMR",
    "REACH_OBJECTS",
    "ClassificationResult",
    "GaussianHMM",
    "GaussianMixture",
    "KernelPCA",
    "PostureEstimator",
    "PostureSet",
    "ReachSet",
    "ReachTrial",
    "ReconstructionResult",
    "ReductionResult",
    "ReplicationResult",
    "SequenceClassifier",
    "SynergyPrior",
    "center_by_subject",
    "check_joint_names",
    "check_samples",
    "classify_loso",
    "compare_reduction",
    "evaluate_reconstruction",
    "fit_gmm",
    "fit_gmr",
    "fit_hmm",
    "fit_kpca",
    "fit_regression",
    "fit_sequence_classifier",
    "fit_synergy_prior",
    "kmeans_pp",
    "load_postures",
    "load_reaches",
    "log_gaussian",
    "mean_fill",
    "phase_resample",
    "replicate_loso",
    "select_sensors",
]
