"""Run every benchmark and print the README performance table (``make bench``)."""

from __future__ import annotations

import os
import platform
import sys

sys.path.insert(0, os.path.dirname(__file__))

import bench_grasp
import bench_mapping
import bench_mocap
import bench_port
import bench_softhand
import bench_stations
import bench_stats
import bench_synergy
import bench_teleop


def main() -> None:
    print(f"python {platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores\n")
    rows = bench_synergy.main() + bench_softhand.main() + bench_port.main() + bench_teleop.main()
    rows += bench_grasp.main() + bench_mapping.main() + bench_stations.main() + bench_stats.main()
    rows += bench_mocap.main()
    print("\n| benchmark | median | p99 | baseline median (same run) | ratio |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
