"""Issue 10's robot-hand built-ins ``dlr-hit-ii`` and ``first-hand`` (seed 000 slides 5, 34-36).

Import and ``hands check`` (nothing guessed), ``hands list``, their kinematics against what was
chosen (the First Hand is the paradigmatic hand with the changes of slide 36; the DLR/HIT-like
fingers are identical, 1.5 times human, DIP = PIP), and the grasp analysis with synergies on a
fingertip grasp of each.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("mujoco")

import mujoco

from handsdvi.cli.hands import app
from handsdvi.devices.hands import BUILTIN_HANDS, ImportedHand, builtin_hand, hand_names
from handsdvi.devices.hands.builtin_dlr_hit import DLR_HIT_DIMENSIONS
from handsdvi.devices.hands.builtin_first_hand import FIRST_HAND_LENGTH, FIRST_HAND_SPRINGS
from handsdvi.errors import ModelError
from handsdvi.grasp import Contact, Grasp, analyze_grasp, synergy_sweep
from handsdvi.kinematics import ParadigmaticHand
from handsdvi.kinematics.grasp_postures import primitive_posture
from handsdvi.mapping import ActuatedHand, HandPair, SynergyMapping, make_mapping

NEW = {  # name: (joints, actuators, fingertips)
    "dlr-hit-ii": (17, 13, 4),
    "first-hand": (20, 16, 5),
}


@pytest.fixture(scope="module", params=list(NEW))
def hand(request: pytest.FixtureRequest) -> ImportedHand:
    return builtin_hand(request.param)


def _cli(*args: str) -> dict:  # type: ignore[type-arg]
    r = CliRunner().invoke(app, [*args, "--json"])
    assert r.exit_code == 0, (r.output, r.exception)
    return json.loads(r.stdout)


def _jid(h: ImportedHand, name: str) -> int:
    return int(mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_JOINT, name))


# ------------------------------------------------------------------------- import and CLI
def test_hands_list_shows_both() -> None:
    rows = {r["name"]: r for r in _cli("list")["hands"]}
    for name in NEW:
        assert name in BUILTIN_HANDS and name in hand_names()
        assert rows[name]["kind"] == "builtin" and rows[name]["path"] is None


@pytest.mark.parametrize("name", list(NEW))
def test_hands_check_finds_every_fingertip_and_guesses_nothing(name: str) -> None:
    doc = _cli("check", name)
    n, na, nf = NEW[name]
    assert (doc["n_joints"], doc["n_actuators"], doc["n_fingertips"]) == (n, na, nf)
    assert doc["warnings"] == []
    assert doc["servo"] is True
    assert doc["fingertip_sites"] == [f"{f}_tip" for f in doc["fingertips"]]
    assert doc["human_fingers"] == doc["fingertips"]  # each finger is the human one it names
    assert doc["palm"] == "palm"
    tips = np.asarray(doc["fingertip_positions_mid"])
    assert tips.shape == (nf, 3) and np.all(np.isfinite(tips))


def test_imports_with_its_couplings(hand: ImportedHand) -> None:
    n, na, nf = NEW[hand.name]
    assert (hand.n_joints, hand.n_actuators, hand.n_fingertips) == (n, na, nf)
    assert hand.warnings == ()
    ratio = 1.0 if hand.name == "dlr-hit-ii" else 2.0 / 3.0  # DLR steel coupling; tendon 3:2
    got = {c.joint: (c.leader, c.multiplier, c.offset) for c in hand.couplings}
    want = {}
    for j in hand.joint_names:
        if j.lower().endswith("_dip"):
            want[j] = (j[: -len("dip")] + ("pip" if j.endswith("dip") else "PIP"), ratio, 0.0)
    assert got.keys() == want.keys() and len(want) == n - na
    for j, (leader, m, _) in want.items():
        assert got[j][0] == leader and got[j][1] == pytest.approx(m) and got[j][2] == 0.0
    # the coupling holds in the simulated model: servos to mid-range, a DIP follows its PIP
    data = mujoco.MjData(hand.model)
    data.ctrl[:] = hand.mid_actuation()
    for _ in range(500):  # 1 s
        mujoco.mj_step(hand.model, data)
    for j, (leader, m, _) in want.items():
        qj, ql = (data.qpos[hand.model.jnt_qposadr[_jid(hand, x)]] for x in (j, leader))
        assert ql > 0.3 and qj == pytest.approx(m * ql, abs=0.01)
    # the MJCF text rebuilds the same model (servos and equalities included)
    m2 = mujoco.MjModel.from_xml_string(hand.mjcf)
    assert (m2.nu, m2.neq, m2.njnt) == (hand.model.nu, hand.model.neq, hand.model.njnt)


def test_takes_no_hand_file() -> None:
    from handsdvi.devices.hands import open_hand

    with pytest.raises(ModelError, match="takes no hand file"):
        open_hand("first-hand", "hand.yaml")


# ------------------------------------------------------------------------- DLR/HIT Hand II-like
def test_dlr_hit_fingers_are_identical_and_one_and_a_half_human() -> None:
    h = builtin_hand("dlr-hit-ii")
    d = DLR_HIT_DIMENSIONS
    length = d["proximal"] + d["medial"] + d["distal"]
    human = ParadigmaticHand(hand_length=0.19).segment_lengths["index"][1:]  # 95 mm
    assert length / sum(human) == pytest.approx(1.5, abs=0.06)
    x = h.fingertip_positions(np.zeros(h.n_joints))
    data = mujoco.MjData(h.model)
    mujoco.mj_kinematics(h.model, data)
    for f in h.finger_names:
        base = data.xpos[h.model.body(f"{f}_mcp_link").id]  # palm is the world here
        assert np.linalg.norm(x[h.finger_names.index(f)] - base) == pytest.approx(length)
    # the drives' torque limits are in the model, whatever servo drives the joint
    for j in ("index_mcp", "thumb_base"):
        assert h.model.jnt_actfrcrange[_jid(h, j)] == pytest.approx([-d["tau_base"], d["tau_base"]])
    assert h.model.jnt_actfrcrange[_jid(h, "ring_pip")][1] == pytest.approx(d["tau_pip"])


def test_dlr_hit_thumb_base_swings_the_thumb_into_opposition() -> None:
    h = builtin_hand("dlr-hit-ii")
    q = np.zeros(h.n_joints)
    t = h.finger_names.index("thumb")
    flat = h.fingertip_positions(q)[t]
    assert abs(flat[2]) < 1e-9  # base 0: the thumb lies in the palm plane
    q[h.joint_names.index("thumb_base")] = math.pi / 2
    opposed = h.fingertip_positions(q)[t]
    assert opposed[2] > 0.08  # in front of the palm (z palmar)
    q[h.joint_names.index("thumb_mcp")] = 0.8
    flexed = h.fingertip_positions(q)[t]
    assert flexed[1] < opposed[1] - 0.05  # its flexion now closes across the palm (ulnarly)
    # the fingers flex to the same side as the opposed thumb comes from
    q2 = np.zeros(h.n_joints)
    q2[h.joint_names.index("index_mcp")] = 1.0
    assert h.fingertip_positions(q2)[h.finger_names.index("index")][2] > 0.1


# ------------------------------------------------------------------------- THE First Hand
def test_first_hand_is_the_paradigmatic_hand_with_slide_36_changes() -> None:
    h = builtin_hand("first-hand")
    ph = ParadigmaticHand(hand_length=FIRST_HAND_LENGTH)
    assert "M_ABD" not in h.joint_names  # the middle finger has no abduction
    rng = np.random.default_rng(7)
    lim = ph.limits
    for _ in range(5):
        q20 = rng.uniform(lim[:, 0], lim[:, 1])
        q20[ph.joint_names.index("M_ABD")] = 0.0
        q = np.array(
            [
                0.0 if j == "palm_hypothenar" else q20[ph.joint_names.index(
                    "T_ROT" if j == "palm_thenar" else j)]
                for j in h.joint_names
            ]
        )  # fmt: skip
        np.testing.assert_allclose(h.fingertip_positions(q), ph.fingertips(q20), atol=1e-9)
    # the hypothenar palm joint moves ring and little only, towards the palm side
    q = np.zeros(h.n_joints)
    q0 = h.fingertip_positions(q)
    q[h.joint_names.index("palm_hypothenar")] = math.radians(25.0)
    moved = h.fingertip_positions(q) - q0
    names = list(h.finger_names)
    assert moved[names.index("ring"), 2] > 0.004  # 12 mm from the hinge line
    assert moved[names.index("little"), 2] > 0.01  # 27 mm from it
    for f in ("thumb", "index", "middle"):
        np.testing.assert_allclose(moved[names.index(f)], 0.0, atol=1e-12)


def test_first_hand_has_a_spring_on_every_joint() -> None:
    h = builtin_hand("first-hand")
    for j in h.joint_names:
        i = _jid(h, j)
        kind = "abduction" if j.endswith("_ABD") else "palm" if j.startswith("palm") else "flexion"
        assert h.model.jnt_stiffness[i] == pytest.approx(FIRST_HAND_SPRINGS[kind]), j
        assert h.model.qpos_spring[h.model.jnt_qposadr[i]] == 0.0  # rest: the open hand
    # the springs open the hand: released from a closed posture with the servos off, it opens
    m = mujoco.MjModel.from_xml_string(h.mjcf)
    m.actuator_gainprm[:, 0] = 0.0
    m.actuator_biasprm[:, 1:3] = 0.0
    m.opt.gravity[:] = 0.0  # springs and damping only
    data = mujoco.MjData(m)
    for j in ("I_MCP", "M_MCP", "R_MCP"):
        data.qpos[m.jnt_qposadr[m.joint(j).id]] = 1.0
    for _ in range(1500):  # 3 s
        mujoco.mj_step(m, data)
    for j in ("I_MCP", "M_MCP", "R_MCP"):
        assert abs(data.qpos[m.jnt_qposadr[m.joint(j).id]]) < 0.1


# ------------------------------------------------------------------------- grasp analysis
def _fingertip_grasp(h: ImportedHand) -> tuple[Grasp, np.ndarray]:
    """A precision grasp: the human precision posture mapped by the joint mapping, contacts
    at the fingertips with normals towards their centroid, 2 N of weight (palm frame)."""
    robot = ActuatedHand(h)
    pair = HandPair(robot)
    mp = make_mapping("joint", pair)
    a = mp.map(primitive_posture(0.8, 1.0))
    q = h.joints_from_actuators(a)
    tips = h.fingertip_positions(q)
    center = tips.mean(axis=0)
    contacts = [
        Contact.on_body(b, p, (center - p) / np.linalg.norm(center - p), mu=0.8)
        for b, p in zip(h.fingertip_bodies, tips, strict=True)
    ]
    S_r = SynergyMapping(pair, n_synergies=3).S_r  # (n_a, 3): actuation space
    grasp = Grasp(h, q, tuple(contacts), center, [0.0, 0.0, -2.0, 0.0, 0.0, 0.0])
    return grasp, h.C @ S_r  # joint-space synergies (n, 3)


def test_grasp_analysis_with_synergies_runs_on_each_hand(hand: ImportedHand) -> None:
    grasp, S = _fingertip_grasp(hand)
    assert grasp.J.shape == (3 * hand.n_fingertips, hand.n_joints)
    assert grasp.rank_G == 6
    full = analyze_grasp(grasp, hand.C)  # every actuator engaged
    assert full.force_closure and full.status == "solved"
    assert full.equilibrium_residual < 1e-6 and full.max_cone_violation <= 1e-6
    sweep = synergy_sweep(grasp, S, n_synergies=[1, 2, 3])
    dims = sweep.controllable_dim[0]
    assert np.all(np.diff(dims) >= 0)  # more synergies never control fewer internal forces
    assert np.all(np.isfinite(sweep.cost[sweep.force_closure]))
    assert np.all(np.isinf(sweep.cost[~sweep.force_closure]))
    if hand.name == "first-hand":  # 3 inherited synergies hold it (seed 000: slides 19-23)
        assert sweep.first_force_closure() == [3]


def test_chain_writer_refuses_a_finger_without_a_fingertip_phalanx() -> None:
    from handsdvi.devices.hands._chain_mjcf import Link, chain_xml

    knuckle = Link(
        "j", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (-1, 1), 0, 0.01, 0.01
    )
    with pytest.raises(ModelError, match="last with a phalanx.*got 0 links"):
        chain_xml([], "tip")
    with pytest.raises(ModelError, match="the last of length 0.*Give the fingertip"):
        chain_xml([knuckle], "tip")
