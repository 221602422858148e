"""Postural synergies: the basis (fit, project, reconstruct, force maps) and its file format."""

from __future__ import annotations

from handsdvi.synergy.basis import Space, SynergyBasis
from handsdvi.synergy.fileformat import FORMAT_NAME, FORMAT_VERSION, load_basis, save_basis

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "Space", "SynergyBasis", "load_basis", "save_basis"]
