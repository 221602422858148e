from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from handsdvi.errors import DataError
from handsdvi.io import load_syngrasp_synergies


def test_syngrasp_synergies_load_as_given(shared: Path) -> None:
    b = load_syngrasp_synergies(shared / "data" / "syngrasp_paradigmatic")
    assert (b.n_dims, b.n_components, b.space) == (20, 15, "joint")
    assert not b.orthonormal
    norms = np.linalg.norm(b.S, axis=0)
    assert 0.95 < norms.min() and norms.max() < 1.28  # not normalised (README: about 1.1-1.27)
    assert b.names[:4] == ("T_ROT", "T_ABD", "T_MCP", "T_IP") and b.names[8] == "M_ABD"
    np.testing.assert_allclose(b.S[8], 0.0)  # middle finger has no abduction in SynGrasp
    np.testing.assert_allclose(b.project(b.mean), 0.0, atol=1e-12)
    sigma = np.arange(15) / 10.0
    np.testing.assert_allclose(b.project(b.reconstruct(sigma)), sigma, atol=1e-10)
    assert np.all(np.isnan(b.variances))


def test_syngrasp_bad_folder(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="file not found"):
        load_syngrasp_synergies(tmp_path)
    scipy.io.savemat(tmp_path / "S_matrix.mat", {"S": np.ones((20, 14))})
    scipy.io.savemat(tmp_path / "qm.mat", {"qm": np.ones((1, 20))})
    with pytest.raises(DataError, match=r"expected S of shape \(20, 15\), got \(20, 14\)"):
        load_syngrasp_synergies(tmp_path)
    scipy.io.savemat(tmp_path / "S_matrix.mat", {"W": np.ones((20, 15))})
    with pytest.raises(DataError, match=r"expected variable 'S', found \['W'\]"):
        load_syngrasp_synergies(tmp_path)
