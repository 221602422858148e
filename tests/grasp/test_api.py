from __future__ import annotations

import subprocess
import sys

import handsdvi.grasp as grasp


def test_every_name_in_all_exists() -> None:
    assert grasp.__all__
    for name in grasp.__all__:
        assert hasattr(grasp, name), name


def test_grasp_imports_without_mujoco_or_the_solver() -> None:
    code = (
        "import sys, handsdvi.grasp; "
        "print('mujoco' in sys.modules, 'clarabel' in sys.modules, 'matplotlib' in sys.modules)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["False", "False", "False"]
