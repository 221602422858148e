"""Data input: postural data sets from MATLAB, CSV and NPZ files; SynGrasp's synergies."""

from __future__ import annotations

from handsdvi.io.readers import Dataset, list_keys, read_dataset
from handsdvi.io.syngrasp import load_syngrasp_synergies

__all__ = ["Dataset", "list_keys", "load_syngrasp_synergies", "read_dataset"]
