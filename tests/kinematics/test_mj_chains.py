"""MuJoCo evaluation of serial chains equals the numpy one."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from handsdvi.kinematics import ParadigmaticHand
from handsdvi.kinematics.mj_chains import MjChains


def test_tips_and_jacobians_match_the_numpy_chains() -> None:
    hand = ParadigmaticHand()
    chains = [hand.chains[f] for f in ("thumb", "index", "ring")]
    fast = MjChains(chains)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-0.5, 1.2, 12)
        tips, J = fast.tips_and_jacobian(q)
        for k, c in enumerate(chains):
            qk = q[4 * k : 4 * k + 4]
            np.testing.assert_allclose(tips[k], c.tip_position(qk), atol=1e-12)
            np.testing.assert_allclose(fast.tips(q)[k], c.tip_position(qk), atol=1e-12)
            Jk = np.zeros((3, 12))
            Jk[:, 4 * k : 4 * k + 4] = c.jacobian(qk)
            np.testing.assert_allclose(J[3 * k : 3 * k + 3], Jk, atol=1e-12)
