"""The fixed-rate loop on a simulated clock (exact) and, loosely, on the real one."""

from __future__ import annotations

import numpy as np
import pytest

from handsdvi.errors import DataError
from handsdvi.runtime.loop import FixedRateLoop, SimulatedClock


def test_an_absolute_schedule_with_misses_counted() -> None:
    clock = SimulatedClock()
    loop = FixedRateLoop(1000.0, clock=clock)
    seen: list[tuple[int, float]] = []

    def step(k: int, t: float) -> None:
        seen.append((k, t))
        clock.advance(0.0025 if k == 10 else 0.0002)  # one step takes 2.5 periods

    st = loop.run(step, n_steps=100)
    assert st.steps == 100 and [k for k, _ in seen] == list(range(100))
    np.testing.assert_allclose([t for _, t in seen], np.arange(100) * 1e-3, atol=1e-12)
    # step 10 ends at 12.5 ms, after its next deadline (11 ms); step 11 then starts 1.5 periods
    # late and ends at 12.7 ms, after 12 ms: two overruns; step 12 starts 0.7 periods late
    assert st.overruns == 2
    assert st.late_starts == 2 and st.deadline_miss_ratio == pytest.approx(0.02)
    assert st.lateness_hist == (98, 0, 1, 1)
    assert st.slack.min == pytest.approx(1e-3 - 2.5e-3)
    assert st.achieved_rate_hz == pytest.approx(1000.0, rel=0.02)
    j = st.as_json()
    assert (
        j["steps"] == 100
        and j["overruns"] == 2
        and j["dt_ms"]["p50"] == pytest.approx(1.0, abs=0.005)
    )


def test_a_long_stall_drops_periods_instead_of_bursting() -> None:
    clock = SimulatedClock()
    starts: list[float] = []

    def step(k: int, t: float) -> None:
        starts.append(clock.now())
        clock.advance(0.0102 if k == 5 else 0.0001)  # one stall of 10.2 periods

    st = FixedRateLoop(1000.0, clock=clock).run(step, n_steps=40)
    assert st.skipped == 9  # periods 6..14 dropped while step 5 ran to 15.2 ms; 15 ran late
    assert st.steps + st.skipped == 40
    assert np.all(np.diff(starts[7:]) == pytest.approx(1e-3))  # even spacing resumed
    assert st.deadline_miss_ratio == pytest.approx((st.late_starts + 9) / 40)


def test_stop_by_duration_or_by_the_step() -> None:
    clock = SimulatedClock()
    loop = FixedRateLoop(500.0, clock=clock)
    assert loop.run(lambda k, t: None, duration=0.1).steps == 50
    assert loop.run(lambda k, t: k == 4, n_steps=100).steps == 5


def test_bad_parameters() -> None:
    with pytest.raises(DataError, match="rate_hz"):
        FixedRateLoop(0.0)
    with pytest.raises(DataError, match="spin"):
        FixedRateLoop(1000.0, spin=0.002)
    with pytest.raises(DataError, match="n_steps or duration"):
        FixedRateLoop(1000.0, clock=SimulatedClock()).run(lambda k, t: None)


def test_the_real_clock_runs_the_schedule() -> None:
    # correctness only (timing belongs to benchmarks): every period ran in order or, if the
    # machine stalled the process for more than 3 periods, was counted as skipped
    st = FixedRateLoop(1000.0).run(lambda k, t: None, n_steps=50)
    assert st.steps + st.skipped == 50 and st.dt.n == st.steps - 1 and st.dt.min > 0


def test_spread_percentiles_within_a_bin_in_constant_memory() -> None:
    from handsdvi.runtime.loop import Spread

    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(1e-3, 1e-4, 50_000), [-0.5, 0.02]])  # and two outliers
    sp = Spread(0.0, 1e-2, 2000)  # 5 us bins
    for v in x:
        sp.add(float(v))
    assert sp.n == x.size and len(sp.hist) == 2002
    assert (sp.min, sp.max) == (x.min(), x.max()) and sp.mean == pytest.approx(x.mean())
    for p in (1.0, 50.0, 99.0):
        assert abs(sp.percentile(p) - np.percentile(x, p)) <= 5e-6
    assert sp.percentile(0.0) == x.min() and sp.percentile(100.0) == x.max()
    assert Spread(0.0, 1.0).percentile(50.0) == 0.0
    with pytest.raises(DataError, match="expected lo < hi"):
        Spread(1.0, 0.0)
