"""Benchmark of the closed bilateral loop (issue 5): one 1 ms step of the whole session.

Operator (finger impedance), worn master (IK, encoders, rendering), synergy port (impedance
law), SoftHand (motor loop, observer, MuJoCo), in contact with an 8 cm ball. Target: >= 5x real
time (median step <= 200 us). Measured with the haptic side at 1 kHz and at 500 Hz (the SoftHand
always at 1 kHz). Baseline, same run: the SoftHand's own 1 kHz step (motor loop + MuJoCo)
alone, the floor of any closed loop.
"""

from __future__ import annotations

import functools

import numpy as np

from _timing import measure, report
from handsdvi.sim.objects import ObjectSpec
from handsdvi.sim.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.sim.operator_calibration import calibrate_operator
from handsdvi.sim.teleop import TeleopSession


def _session(master: str, decimation: int) -> tuple[TeleopSession, np.ndarray]:
    prof = OperatorProfile("bench", 0.09)
    cal = calibrate_operator(prof, "simplified", master)
    ball = ObjectSpec("sphere", (0.04,))
    s = TeleopSession(cal, prof, "impedance", master, ball, haptic_decimation=decimation)
    g = GraspIntent(prof, [Grasp(1.0)], 1.5, 10.0, 0.0, 0.0)
    s.settle(g(0.0))
    for k in range(2000):  # close on the ball: the rest runs in contact
        s.step(g(k * 1e-3))
    return s, g(2.0)


def main() -> list[str]:
    rows = []
    for master, decimation in (("hglove", 1), ("hglove", 2), ("hexotrac", 1)):
        s, q = _session(master, decimation)
        rate = f"{1000 // decimation} Hz haptics"
        ours = measure(f"TeleopSession.step ({master})", functools.partial(s.step, q), calls=4000)
        base = measure("SoftHand slave step alone", s.rig.slave.step, calls=3000)
        rtf = 1e-3 / float(np.mean(ours.samples))  # mean: decimated steps are bimodal
        print(f"  real-time factor {rtf:.1f}x ({master}, {rate})")
        rows.append(
            report(
                f"closed bilateral loop, one 1 ms step ({master}, {rate}, ball contact); "
                f"{rtf:.1f}x real time (mean step)",
                ours,
                base,
            )
        )
    return rows


if __name__ == "__main__":
    main()
