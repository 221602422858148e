"""Serial chains evaluated by MuJoCo: the same kinematics as :class:`SerialChain`, at C speed.

:class:`MjChains` builds a MuJoCo model of one or more :class:`~handsdvi.kinematics.chain.
SerialChain` sharing a base frame (one body per joint: the body's pose in its parent is the
joint's origin ``O_i``, the hinge its axis, a site at the chain's tip) and reads tip positions
and position Jacobians from ``mj_kinematics`` / ``mj_jacSite``. A mapping's hot loop then pays a
few microseconds per hand instead of the dozen numpy calls of a vectorised evaluation. The
results equal :meth:`SerialChain.tip_position` and :meth:`SerialChain.jacobian` to rounding
(tests/kinematics/test_mj_chains.py).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.kinematics.chain import SerialChain

__all__ = ["MjChains"]

FloatArray = NDArray[np.float64]


class MjChains:
    """Tips and tip Jacobians of serial chains on a common base, computed by MuJoCo.

    Parameters
    ----------
    chains : sequence of SerialChain
        ``m`` chains, expressed in one base frame; their joints are stacked chain by chain
        (``n = sum of n_joints``).

    Raises
    ------
    ImportError
        MuJoCo is not installed (callers fall back to the numpy evaluation).
    """

    def __init__(self, chains: Sequence[SerialChain]) -> None:
        mj = importlib.import_module("mujoco")
        self._mj = mj
        spec = mj.MjSpec()
        spec.modelname = "chains"
        quat = np.zeros(4)
        for k, c in enumerate(chains):
            parent = spec.worldbody
            for i in range(c.n_joints):
                T = np.asarray(c.origins[i])
                mj.mju_mat2Quat(quat, np.ascontiguousarray(T[:3, :3]).ravel())
                body = parent.add_body(name=f"c{k}_{i}", pos=T[:3, 3], quat=quat)
                body.explicitinertial = True
                body.mass, body.inertia = 1e-3, [1e-7, 1e-7, 1e-7]
                body.add_joint(
                    name=f"c{k}_j{i}", type=mj.mjtJoint.mjJNT_HINGE, axis=np.asarray(c.axes[i])
                )
                parent = body
            parent.add_site(name=f"tip{k}", pos=np.asarray(c.tip))
        self.model: Any = spec.compile()
        self._data = mj.MjData(self.model)
        self.m = len(chains)
        self.n = int(self.model.nq)
        self._tips = np.empty((self.m, 3))
        self._jac = np.empty((self.m, 3, self.n))

    def tips(self, q: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Tip positions (m, 3) at the stacked joint angles ``q`` (n,)."""
        d = self._data
        d.qpos[:] = q
        self._mj.mj_kinematics(self.model, d)
        if out is None:
            return np.array(d.site_xpos)
        out[:] = d.site_xpos
        return out

    def tips_list(self, q: FloatArray) -> list[list[float]]:
        """Tip positions as nested lists (for plain-Python arithmetic downstream)."""
        d = self._data
        d.qpos[:] = q
        self._mj.mj_kinematics(self.model, d)
        out: list[list[float]] = d.site_xpos.tolist()
        return out

    def tips_and_jacobian(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Tips (m, 3) and the stacked position Jacobian (3m, n); owned buffers, reused."""
        mj, d = self._mj, self._data
        d.qpos[:] = q
        mj.mj_kinematics(self.model, d)
        mj.mj_comPos(self.model, d)
        self._tips[:] = d.site_xpos
        for k in range(self.m):
            mj.mj_jacSite(self.model, d, self._jac[k], None, k)
        return self._tips, self._jac.reshape(3 * self.m, self.n)
