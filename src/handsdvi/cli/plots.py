"""PNG figures of the CLI's ``--plot`` options (matplotlib, Agg backend, written atomically)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from handsdvi._atomic import atomic_write
from handsdvi.errors import DataError
from handsdvi.synergy import SynergyBasis


def plot_basis(
    basis: SynergyBasis, path: str | os.PathLike[str], title: str = "", n_synergies: int = 3
) -> Path:
    """Draw the variance bars (per synergy and cumulative) and the first synergies' loadings.

    Parameters
    ----------
    basis : SynergyBasis
    path : path-like
        Destination PNG; its directory must exist.
    title : str
        Figure title.
    n_synergies : int
        How many synergies' loadings to draw (at most ``basis.n_components``).

    Returns
    -------
    Path
        The written file.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    target = Path(path)
    if not target.parent.is_dir():
        raise DataError(f"--plot: directory {target.parent} does not exist; create it first")
    m = min(n_synergies, basis.n_components)
    fig, axes = plt.subplots(
        1, 1 + m, figsize=(4.2 * (1 + m), 4.2 + 0.08 * basis.n_dims), constrained_layout=True
    )
    ax = axes[0]
    k = np.arange(1, basis.n_components + 1)
    if np.all(np.isnan(basis.explained_variance_ratio)):
        ax.bar(k, np.linalg.norm(basis.S, axis=0), color="tab:gray")
        ax.set_ylabel("column norm (variance unknown)")
    else:
        ax.bar(k, 100 * basis.explained_variance_ratio, color="tab:blue", label="per synergy")
        ax.plot(k, 100 * basis.cumulative, "o-", color="tab:orange", label="cumulative")
        ax.set_ylabel("variance explained (%)")
        ax.set_ylim(0, 105)
        ax.legend(loc="center right")
    ax.set_xlabel("synergy")
    ax.set_title("variance")
    y = np.arange(basis.n_dims)
    for c in range(m):
        a = axes[1 + c]
        col = basis.S[:, c]
        a.barh(y, col, color=np.where(col >= 0, "tab:green", "tab:red"))
        a.set_yticks(y, basis.names, fontsize=7)
        a.invert_yaxis()
        a.axvline(0, color="k", lw=0.5)
        evr = basis.explained_variance_ratio[c]
        a.set_title(f"synergy {c + 1}" + ("" if np.isnan(evr) else f" ({100 * evr:.1f}%)"))
    if title:
        fig.suptitle(title)
    with atomic_write(target) as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    return target
