"""Shared timing helpers of the benchmarks: per-call samples, median and p99, ratios."""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Timing:
    """Per-call timings of one benchmarked function (seconds)."""

    name: str
    samples: np.ndarray

    @property
    def median(self) -> float:
        return float(np.median(self.samples))

    @property
    def p99(self) -> float:
        return float(np.percentile(self.samples, 99))


def measure(
    name: str, fn: Callable[[], object], calls: int, inner: int = 1, warmup: int = 3
) -> Timing:
    """Time ``calls`` samples of ``inner`` back-to-back calls of ``fn``; per-call seconds."""
    for _ in range(warmup):
        fn()
    samples = np.empty(calls)
    gc.disable()
    try:
        for i in range(calls):
            t0 = time.perf_counter_ns()
            for _ in range(inner):
                fn()
            samples[i] = (time.perf_counter_ns() - t0) / inner * 1e-9
    finally:
        gc.enable()
    return Timing(name, samples)


def fmt(seconds: float) -> str:
    """Format a duration with a unit that keeps three significant digits."""
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds / 1e-9:.3g} ns"


def report(title: str, ours: Timing, baseline: Timing) -> str:
    """Print one comparison and return its markdown table row."""
    ratio = ours.median / baseline.median
    print(f"{title}")
    for t in (ours, baseline):
        print(f"  {t.name:<38s} median {fmt(t.median):>9s}   p99 {fmt(t.p99):>9s}")
    print(f"  ratio ours/baseline (median)           {ratio:.2f}")
    return (
        f"| {title} | {fmt(ours.median)} | {fmt(ours.p99)} | {fmt(baseline.median)} | {ratio:.2f} |"
    )
