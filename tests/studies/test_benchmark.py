"""Seed 002 §III-B grasp benchmark on the simulated SoftHand: objects, script, judge, scores."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from handsdvi.devices.objects import ObjectSpec, preset
from handsdvi.devices.softhand.identification import identified_model
from handsdvi.devices.softhand.mujoco.model import (
    HAND_Z0,
    PALM_SURFACE_Z,
    palm_to_world,
    softhand_mjcf,
)
from handsdvi.devices.softhand.mujoco.sim import SoftHandSim
from handsdvi.devices.softhand.rig import DT, make_rig
from handsdvi.errors import DataError, ModelError
from handsdvi.studies import benchmark as bm

NAMES = (
    "water-bottle",
    "pliers",
    "phone-charger",
    "screwdriver",
    "spray-bottle",
    "cup",
    "sponge",
    "t-shirt",
)
SCRIPT = bm.BenchmarkScript()
T_OPEN = SCRIPT.t_lift_end + 0.5 * SCRIPT.t_transport  # half-way through the transport


def never(t: float, sim: SoftHandSim) -> float:
    return 0.0


def release_in_transit(t: float, sim: SoftHandSim) -> float:
    return 0.0 if t >= T_OPEN else SCRIPT.intent(t)


def weak(t: float, sim: SoftHandSim) -> float:
    return 0.7 * SCRIPT.intent(t)


@pytest.fixture(scope="module")
def intent_scores() -> dict[str, list[float]]:
    """The whole benchmark (8 objects x 10 trials) with the script's own intent."""
    return bm.run_benchmark()


# ---------------------------------------------------------------------- objects
def test_the_eight_objects_in_the_seed_order() -> None:
    assert tuple(bm.BENCHMARK_OBJECTS) == NAMES
    with pytest.raises(TypeError):
        bm.BENCHMARK_OBJECTS["kettle"] = preset("mug")  # type: ignore[index]


def _volume(o: ObjectSpec) -> float:
    if o.kind == "cylinder":
        return math.pi * o.size[0] ** 2 * 2 * o.size[1]
    return 8.0 * o.size[0] * o.size[1] * o.size[2]


def test_objects_are_physically_sensible() -> None:
    for name, o in bm.BENCHMARK_OBJECTS.items():
        assert o.name == name and not o.fixed and o.kind in ("cylinder", "box")
        assert 0.03 <= o.mass <= 0.6, name
        assert o.friction is not None and 0.4 <= o.friction <= 1.0, name
        assert 100.0 <= o.mass / _volume(o) <= 4000.0, name  # kg/m^3 of the envelope
        assert all(0.012 <= 2 * s <= 0.15 for s in o.size), name
        if name in ("sponge", "t-shirt"):
            assert o.stiffness is not None and 100.0 <= o.stiffness <= 1000.0
        else:
            assert o.rigid, name
        # standing on the floor (world z = 0), 2 mm in front of the palm
        bottom = palm_to_world(o.center)[2] - o.size[1]
        assert bottom == pytest.approx(0.0005, abs=1e-6), name
        SoftHandSim(obj=o, transport=True)  # clear of the open hand, or ModelError
    k_sponge = bm.BENCHMARK_OBJECTS["sponge"].stiffness
    k_shirt = bm.BENCHMARK_OBJECTS["t-shirt"].stiffness
    assert k_sponge is not None and k_shirt is not None
    assert k_sponge < k_shirt  # foam is softer than rolled cotton


def test_trials_are_jittered_and_reproducible() -> None:
    for name in ("pliers", "cup"):
        base = bm.BENCHMARK_OBJECTS[name]
        trials = [bm.trial_setup(name, i) for i in range(10)]
        assert len({t.obj.center for t in trials}) == 10
        assert len({t.noise_seed for t in trials}) == 10
        for t in trials:
            dx = t.obj.center[0] - base.center[0]
            assert abs(dx) <= 0.003 and t.obj.center[1] == base.center[1]
            assert abs(t.obj.yaw) <= math.radians(5.0)
            assert (t.obj.yaw != 0.0) == (base.kind == "box")
            if base.kind == "box":  # the half depth out of the palm, turned
                c, s = math.cos(t.obj.yaw), abs(math.sin(t.obj.yaw))
                depth = base.size[2] * c + base.size[0] * s
            else:
                depth = base.size[0]
            gap = t.obj.center[2] - PALM_SURFACE_Z - depth
            assert 0.002 <= gap <= 0.005  # 2-5 mm from the palm
        assert bm.trial_setup(name, 3) == bm.trial_setup(name, 3)
        assert bm.trial_setup(name, 3, seed=1).obj != bm.trial_setup(name, 3).obj


def test_yaw_turns_a_box_and_leaves_the_default_model_alone() -> None:
    box = preset("box")
    assert box.yaw == 0.0
    assert softhand_mjcf(obj=dataclasses.replace(box, yaw=0.0)) == softhand_mjcf(obj=box)
    turned = mujoco.MjModel.from_xml_string(
        softhand_mjcf(obj=dataclasses.replace(box, yaw=math.radians(5.0)))
    )
    q = turned.geom("object").quat  # about the body's y axis (the world vertical)
    assert q[0] == pytest.approx(math.cos(math.radians(2.5)))
    assert q[2] == pytest.approx(math.sin(math.radians(2.5)))


# ---------------------------------------------------------------------- transport slide
def test_transport_slide_is_opt_in() -> None:
    default = softhand_mjcf()
    assert "hand_x" not in default and default == softhand_mjcf(transport=False)
    assert "hand_x" in softhand_mjcf(transport=True)
    sim = SoftHandSim()
    names = [sim.model.joint(i).name for i in range(sim.model.njnt)]
    assert "hand_x" not in names and sim.model.nu == 2
    assert sim.hand_x == 0.0
    with pytest.raises(ModelError, match="transport=True"):
        sim.set_hand_x(0.1)

    sim = SoftHandSim(transport=True)
    sim.set_hand_x(0.1)
    for _ in range(300):
        sim.step(0.0)
    assert sim.hand_x == pytest.approx(0.1, abs=1e-3)
    assert sim.hand_height == pytest.approx(HAND_Z0, abs=5e-4)  # the servo sags 0.2 mm
    tip = sim.data.site_xpos[sim.model.site("M_tip").id]
    assert tip[0] == pytest.approx(0.335, abs=2e-3)  # the whole hand moved along world x
    for bad in (0.5, math.nan):
        with pytest.raises(DataError, match="set_hand_x"):
            sim.set_hand_x(bad)


# ---------------------------------------------------------------------- script
def test_script_phases_and_minimum_jerk_profiles() -> None:
    s = SCRIPT
    assert s.duration == pytest.approx(4.2) and s.n_steps == 4200
    assert s.wrist(0.0) == (0.0, HAND_Z0)
    assert s.wrist(s.t_lift_start + 0.5 * s.t_lift) == pytest.approx((0.0, HAND_Z0 + 0.05))
    assert s.wrist(s.t_lift_end) == pytest.approx((0.0, HAND_Z0 + 0.10))
    assert s.wrist(s.t_lift_end + 0.5 * s.t_transport) == pytest.approx((0.10, HAND_Z0 + 0.10))
    assert s.wrist(s.duration + 1.0) == pytest.approx((0.20, HAND_Z0 + 0.10))
    # minimum jerk: at rest at both ends of a move, peak speed 1.875 x the mean
    h = 1e-4
    for t in (s.t_lift_start, s.t_lift_end, s.t_transport_end):
        for i in (0, 1):
            v = (s.wrist(t + h)[i] - s.wrist(t - h)[i]) / (2 * h)
            assert abs(v) < 1e-3
    mid = s.t_lift_end + 0.5 * s.t_transport
    v_peak = (s.wrist(mid + h)[0] - s.wrist(mid - h)[0]) / (2 * h)
    assert v_peak == pytest.approx(1.875 * s.transport / s.t_transport, rel=1e-4)
    assert s.intent(0.0) == 0.0 and s.intent(s.t_reach) == 0.0
    assert s.intent(s.t_reach + 0.5 * s.t_close) == pytest.approx(0.5)
    assert s.intent(s.t_lift_start) == 1.0 and s.intent(s.duration) == 1.0
    phases = [s.phase(t) for t in (0.1, 0.5, 1.5, 2.0, 3.0, 4.0, 5.0)]
    assert phases == ["reach", "close", "squeeze", "lift", "transport", "hold", "done"]


# ---------------------------------------------------------------------- scores
def test_the_intent_completes_the_benchmark(intent_scores: dict[str, list[float]]) -> None:
    """A good operator: every object completed in >= 8 of 10 trials, mean score >= 0.9."""
    assert tuple(intent_scores) == NAMES
    summary = bm.benchmark_summary(intent_scores)
    for name, scores in intent_scores.items():
        assert len(scores) == 10
        assert scores.count(1.0) >= 8, (name, scores)
        assert summary[name]["completed"] == scores.count(1.0)
    assert np.mean([x for s in intent_scores.values() for x in s]) >= 0.9


def test_a_closure_that_never_closes_scores_zero() -> None:
    scores = bm.run_benchmark(n_trials=1, closure=never)
    assert scores == {name: [0.0] for name in NAMES}


def test_a_closure_short_of_contact_scores_zero() -> None:
    """70 % of the closure stops the fingers short of every object: nothing is grasped."""
    scores = bm.run_benchmark(n_trials=1, closure=weak)
    assert scores == {name: [0.0] for name in NAMES}


def test_opening_in_the_middle_of_the_transport_scores_one_half() -> None:
    for name in NAMES:
        r = bm.run_trial(name, 0, release_in_transit)
        assert r.score == 0.5 and r.outcome == "lost in transit", name
        assert r.object_rise >= bm.LIFT_FRACTION * r.hand_rise
        assert T_OPEN < r.t_decided < SCRIPT.duration
        assert r.n_steps < SCRIPT.n_steps  # stopped once decided


def test_a_callers_own_loop_scores_like_run_trial() -> None:
    """The teleoperation use: the caller steps the rig and feeds the judge itself."""
    setup = bm.trial_setup("cup", 0)
    script = setup.script
    rig = make_rig(setup.obj, identified_model(), seed=setup.noise_seed, transport=True)
    judge = bm.TrialJudge(script)
    with pytest.raises(DataError, match="not decided"):
        _ = judge.score
    for k in range(script.n_steps):
        x, z = script.wrist(k * DT)
        rig.sim.set_hand_x(x)
        rig.sim.set_hand_height(z)
        rig.slave.command(script.intent(k * DT))
        rig.slave.step()
        judge.update((k + 1) * DT, rig.sim)
    ref = bm.run_trial("cup", 0)
    assert judge.decided and judge.outcome == ref.outcome == "completed"
    assert judge.score == ref.score == 1.0
    assert judge.max_deviation == pytest.approx(ref.max_deviation)
    assert rig.sim.hand_x == pytest.approx(script.transport, abs=1e-3)


def _max_sink(sim: SoftHandSim) -> float:
    """Deepest penetration of a force-carrying hand-object contact (m)."""
    m, d = sim.model, sim.data
    obj = m.geom("object").id
    sink = 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        other = int(c.geom[1]) if int(c.geom[0]) == obj else int(c.geom[0])
        if obj not in (int(c.geom[0]), int(c.geom[1])) or m.geom_contype[other] != 1:
            continue
        if c.efc_address >= 0 and d.efc_force[c.efc_address] > 0:
            sink = max(sink, -float(c.dist))
    return sink


def test_fingers_sink_into_the_compliant_objects() -> None:
    sink = {}
    for name in ("sponge", "t-shirt", "cup"):
        setup = bm.trial_setup(name, 0)
        rig = make_rig(setup.obj, identified_model(), seed=setup.noise_seed, transport=True)
        for k in range(round(SCRIPT.t_lift_start / DT)):  # to the end of the squeeze
            rig.slave.command(SCRIPT.intent(k * DT))
            rig.slave.step()
        sink[name] = _max_sink(rig.sim)
    assert sink["sponge"] > 0.006 and sink["t-shirt"] > 0.005
    assert sink["cup"] < 0.001


# ---------------------------------------------------------------------- errors
def test_bad_inputs_raise_data_errors() -> None:
    with pytest.raises(DataError, match=r"unknown benchmark object 'kettle'.*'water-bottle'"):
        bm.trial_setup("kettle", 0)
    with pytest.raises(DataError, match="unknown benchmark object"):
        bm.run_benchmark(n_trials=1, objects=["cup", "kettle"])
    with pytest.raises(DataError, match="trial_index: expected an integer >= 0, got -1"):
        bm.run_trial("cup", -1)
    for bad in (1.5, True, "1"):
        with pytest.raises(DataError, match="trial_index"):
            bm.trial_setup("cup", bad)  # type: ignore[arg-type]
    with pytest.raises(DataError, match="seed"):
        bm.trial_setup("cup", 0, seed=-2)
    with pytest.raises(DataError, match="n_trials"):
        bm.run_benchmark(n_trials=0)
    for kw, msg in (
        ({"lift": math.nan}, "lift: expected a finite value"),
        ({"t_close": math.inf}, "t_close: expected a finite value"),
        ({"t_close": 0.0}, "t_close: expected a duration > 0"),
        ({"transport": 0.5}, "transport: expected -0.3 <= transport <= 0.3"),
        ({"lift": 0.0}, "lift: expected 0 < lift"),
        ({"t_reach": -1.0}, "t_reach"),
    ):
        with pytest.raises(DataError, match=msg):
            bm.BenchmarkScript(**kw)
    with pytest.raises(DataError, match="wrist: t: expected a finite time"):
        SCRIPT.wrist(math.nan)
    with pytest.raises(DataError, match="intent: t"):
        SCRIPT.intent(math.inf)
    with pytest.raises(DataError, match=r"closure\(t, sim\) returned nan"):
        bm.run_trial("cup", 0, lambda t, sim: math.nan)
    with pytest.raises(DataError, match="tolerance"):
        bm.TrialJudge(SCRIPT, tolerance=0.0)
    with pytest.raises(DataError, match="lift_fraction"):
        bm.TrialJudge(SCRIPT, lift_fraction=1.5)
    mug = SoftHandSim(obj=preset("mug"))
    with pytest.raises(DataError, match="finite time"):
        bm.TrialJudge(SCRIPT).update(math.nan, mug)
    with pytest.raises(DataError, match="after the end of the lift"):
        bm.TrialJudge(SCRIPT).update(SCRIPT.t_lift_end + 0.1, mug)
    with pytest.raises(DataError, match=r"expected a non-empty list of 0, 0.5 or 1"):
        bm.benchmark_summary({"cup": [0.3]})
    with pytest.raises(DataError, match="yaw"):
        ObjectSpec("box", (0.01, 0.01, 0.01), yaw=math.nan)


@pytest.mark.slow
def test_the_intent_completes_the_benchmark_for_other_seeds() -> None:
    for seed in (1, 2):
        scores = bm.run_benchmark(seed=seed)
        for name, s in scores.items():
            assert s.count(1.0) >= 8, (seed, name, s)
        assert np.mean([x for s in scores.values() for x in s]) >= 0.9
