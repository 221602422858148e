"""Benchmark of the closed bilateral loop (issue 5): one 1 ms step of the whole session.

Operator (finger impedance), worn master (IK, encoders, rendering), synergy port (impedance
law), a slave (the SoftHand: motor loop, observer, MuJoCo; the Allegro hand: servos, joint
observer, MuJoCo), in contact with an 8 cm ball. Target: >= 5x real
time (median step <= 200 us). Measured with the haptic side at 1 kHz and at 500 Hz (the slave
always at 1 kHz). Baseline, same run: the slave's own 1 kHz step alone, the floor of any closed
loop.

A second figure is the loop a deployment runs, without the simulated person: the master's
encoder readings (recorded from the session) go in, and master reading, port (both channels),
SoftHand and rendering run, as they would with a real operator in the exoskeleton.
"""

from __future__ import annotations

import functools

import numpy as np

from _timing import measure, report
from handsdvi.devices.objects import ObjectSpec
from handsdvi.humans.calibration import calibrate_operator
from handsdvi.humans.operator import Grasp, GraspIntent, OperatorProfile
from handsdvi.teleop.bilateral import TeleopSession


def _session(
    master: str, decimation: int, hand: str = "softhand"
) -> tuple[TeleopSession, np.ndarray]:
    prof = OperatorProfile("bench", 0.09)
    cal = calibrate_operator(prof, "simplified", master)
    ball = ObjectSpec("sphere", (0.04,))
    s = TeleopSession(cal, prof, "impedance", master, ball, haptic_decimation=decimation, hand=hand)
    g = GraspIntent(prof, [Grasp(1.0)], 1.5, 10.0, 0.0, 0.0)
    s.settle(g(0.0))
    for k in range(2000):  # close on the ball: the rest runs in contact
        s.step(g(k * 1e-3))
    return s, g(2.0)


def _control_loop(s: TeleopSession, n: int = 500) -> functools.partial[None]:
    """One step of the loop without the simulated person, replaying recorded encoders."""
    assert s.operator is not None and s.worn is not None
    readings = []
    q = s.operator.q.copy()
    for _ in range(n):
        s.step(q)
        readings.append(s.master.read().q)
    k = [0]
    master, port, slave = s.worn.master, s.port, s.slave
    scale = np.array(slave.z_scale, dtype=float)
    z = np.zeros(slave.k)

    def step() -> None:
        master.set_encoders(readings[k[0] % n])
        k[0] += 1
        m = master.read()
        slave.command(port.position(m.X))
        slave.step()
        np.multiply(slave.z_int(), scale, out=z)
        F = port.force(z, slave.sigma())
        master.render(F, m.q)
        master.step()

    return functools.partial(step)


def main() -> list[str]:
    rows = []
    for hand in ("softhand", "allegro-right"):
        s, _ = _session("hglove", 1, hand)
        ours = measure(f"master + port + {hand} step", _control_loop(s), calls=4000)
        base = measure(f"{hand} slave step alone", s.slave.step, calls=3000)
        rtf = 1e-3 / float(np.mean(ours.samples))
        print(f"  real-time factor {rtf:.1f}x (control loop, hglove, {hand})")
        rows.append(
            report(
                f"bilateral control loop without the simulated person (HGlove readings in, "
                f"port, {hand}, rendering), 1 kHz; {rtf:.1f}x real time (mean step)",
                ours,
                base,
            )
        )
    for master, decimation, hand in (
        ("hglove", 1, "softhand"),
        ("hglove", 2, "softhand"),
        ("hexotrac", 1, "softhand"),
        ("hglove", 1, "allegro-right"),
    ):
        s, q = _session(master, decimation, hand)
        rate = f"{1000 // decimation} Hz haptics"
        ours = measure(
            f"TeleopSession.step ({master}, {hand})", functools.partial(s.step, q), calls=4000
        )
        base = measure(f"{hand} slave step alone", s.slave.step, calls=3000)
        rtf = 1e-3 / float(np.mean(ours.samples))  # mean: decimated steps are bimodal
        print(f"  real-time factor {rtf:.1f}x ({master}, {rate}, {hand})")
        rows.append(
            report(
                f"closed bilateral loop, one 1 ms step ({master}, {rate}, {hand}, ball contact); "
                f"{rtf:.1f}x real time (mean step)",
                ours,
                base,
            )
        )
    return rows


if __name__ == "__main__":
    main()
