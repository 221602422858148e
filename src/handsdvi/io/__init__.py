"""Data input: postural data sets (MATLAB, CSV, NPZ), SynGrasp synergies, GraspIt! eigengrasps."""

from __future__ import annotations

from handsdvi.io.graspit import (
    EigengraspFile,
    list_eigengrasp_files,
    load_eigengrasps,
    read_eigengrasp_file,
)
from handsdvi.io.readers import Dataset, list_keys, read_dataset, read_variable
from handsdvi.io.syngrasp import load_syngrasp_synergies

__all__ = [
    "Dataset",
    "EigengraspFile",
    "list_eigengrasp_files",
    "list_keys",
    "load_eigengrasps",
    "load_syngrasp_synergies",
    "read_dataset",
    "read_eigengrasp_file",
    "read_variable",
]
