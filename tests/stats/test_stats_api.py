from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

MODULES = [
    "handsdvi.stats",
    "handsdvi.stats.datasets",
    "handsdvi.stats.gmm",
    "handsdvi.stats.hmm",
    "handsdvi.stats.gmr",
    "handsdvi.stats.kpca",
    "handsdvi.stats.reconstruct",
    "handsdvi.stats.classify",
]


@pytest.mark.parametrize("name", MODULES)
def test_every_name_in_all_exists(name: str) -> None:
    mod = importlib.import_module(name)
    assert mod.__all__
    for attr in mod.__all__:
        assert hasattr(mod, attr), f"{name}.__all__ lists {attr!r} but it does not exist"


def test_the_package_reexports_every_public_name_of_its_modules() -> None:
    pkg = importlib.import_module("handsdvi.stats")
    for name in MODULES[1:]:
        for attr in importlib.import_module(name).__all__:
            assert attr in pkg.__all__, f"{attr} of {name} is not re-exported"


def test_stats_imports_without_mujoco() -> None:
    code = "import sys, handsdvi.stats; print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
