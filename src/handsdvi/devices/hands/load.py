"""Import any robot hand from its model file (URDF or MJCF) through MuJoCo.

:func:`load_hand` is the one entry point for a hand handsdvi has never seen (seed 000: device
independence; issue 6, item 1): it reads the file without editing it, lets MuJoCo parse it into an
``mujoco.MjSpec``, finds what a model file leaves implicit, adds what the project needs and
compiles the result into an :class:`~handsdvi.devices.hands.ImportedHand`.

The steps (details in the modules named):

1. Read and classify the file (:mod:`.modelfile`): URDF text gets MuJoCo compiler settings
   injected, the tree is checked and ``<mimic>`` tags collected; MJCF is parsed from its path.
2. Compile once as it is, to analyse it (zero-mass links and other MuJoCo errors surface here,
   turned into :class:`~handsdvi.errors.ModelError` with the fix).
3. Decide: hand joints (hinge and slide joints, ordered by the hand file or the model), their
   limits, the couplings (:mod:`.couplings`: mimics, MJCF joint equalities, the hand file;
   :mod:`.coupling_guesses`: mirrored pairs and mirrored mimics), the fingertips and palm
   (:mod:`.fingertips`) and which finger is which (:mod:`.fingers`).
4. Add to the spec (:mod:`.augment`): position servos with the gain rule, coupling equalities,
   gravity compensation, contact settings and fingertip sites; compile again.

Every guess lands in :attr:`ImportedHand.warnings`; the optional YAML hand file
(:mod:`.handfile`) replaces any of them.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handsdvi.devices.hands._mjutil import lookup, names
from handsdvi.devices.hands.augment import augment_spec
from handsdvi.devices.hands.coupling_guesses import (
    fix_mirrored_mimics,
    joint_facts,
    mirrored_pairs,
)
from handsdvi.devices.hands.couplings import (
    DeclaredCoupling,
    actuation_ranges,
    model_equalities,
    resolve_couplings,
)
from handsdvi.devices.hands.fingers import (
    guess_palm,
    guess_tips,
    missing_name_error,
    tips_from_hand_file,
)
from handsdvi.devices.hands.handfile import HandFile, read_hand_file
from handsdvi.devices.hands.model import Coupling, ImportedHand
from handsdvi.devices.hands.modelfile import (
    MOVABLE_URDF_TYPES,
    prepare_urdf,
    read_model_text,
    urdf_info,
)
from handsdvi.errors import ModelError

__all__ = ["Transmission", "build_hand", "load_hand"]

FloatArray = NDArray[np.float64]

_HINGE, _SLIDE = 3, 2
_HELD_MIMIC = "URDF <mimic> (a MuJoCo joint equality)"
_UNLIMITED_HINGE = (-np.pi, np.pi)
_UNLIMITED_SLIDE = (-0.1, 0.1)


@dataclass(frozen=True)
class Transmission:
    """A hand's own actuation, kept as it is (an underactuated hand such as the SoftHand).

    Attributes
    ----------
    actuators : tuple of str
        The model's actuators that drive the hand, ``n_a`` names.
    actuator_joints : tuple of str
        What each drives (e.g. the motor shaft joint).
    C : ndarray, shape (n, n_a)
        Free-motion joint displacement per actuator coordinate.
    d : ndarray, shape (n,)
        Joint positions at zero actuation.
    actuation_range : ndarray, shape (n_a, 2)
        Range of the actuator coordinates (e.g. the motor output angle, rad).
    ctrl_range : ndarray, shape (n_a, 2)
        Command range (the actuators' units, e.g. N m).
    """

    actuators: tuple[str, ...]
    actuator_joints: tuple[str, ...]
    C: FloatArray
    d: FloatArray
    actuation_range: FloatArray
    ctrl_range: FloatArray


def _mujoco() -> ModuleType:
    try:
        return importlib.import_module("mujoco")
    except ImportError as e:  # pragma: no cover - mujoco is a dependency of the sim extra
        raise ModelError(
            f"importing a hand needs MuJoCo, which is not installed ({e}); install it with "
            "`pip install mujoco` (or `pip install handsdvi[sim]`)."
        ) from e


def _compile(spec: Any, origin: str, hand_file: HandFile) -> Any:
    """Compile ``spec``; turn MuJoCo's errors into ModelErrors that name the fix."""
    try:
        return spec.compile()
    except ValueError as e:
        msg = str(e)
        m = re.search(r"Element name '([^']*)'", msg)
        element = m.group(1) if m else "?"
        if "mass and inertia of moving bodies" in msg:
            have = hand_file.min_link_mass
            raise ModelError(
                f"{origin}: link {element!r} moves but has no mass or inertia (MuJoCo: "
                f"{msg.splitlines()[0].removeprefix('Error: ')}); balanceinertia cannot fix a zero "
                "mass. Expected every moving link to have mass: give it an <inertial> (or a "
                "collision geometry) in the model, or add `min_link_mass: 0.001` (kg) to the "
                "hand file" + (f" (it has {have}, still too small)" if have else "") + "."
            ) from e
        low = msg.lower()
        if any(k in low for k in ("error opening file", "resource not found", "could not open")):
            raise ModelError(
                f"{origin}: MuJoCo could not read a file the model needs ({msg.strip()}). Mesh "
                "paths resolve relative to the model's folder; check that the meshes are there."
            ) from e
        raise ModelError(f"{origin}: MuJoCo could not compile the model: {msg.strip()}") from e


def _parse(mj: ModuleType, text: str | None, path: Path | None, origin: str) -> Any:
    try:
        if text is not None:
            return mj.MjSpec.from_string(text)
        return mj.MjSpec.from_file(str(path))
    except ValueError as e:
        raise ModelError(f"{origin}: MuJoCo could not parse the model: {str(e).strip()}") from e


def load_hand(path: str | Path, hand_file: str | Path | HandFile | None = None) -> ImportedHand:
    """Import a robot hand from a URDF or MJCF file.

    Parameters
    ----------
    path : str or Path
        The model file. URDF mesh paths resolve relative to its folder (``package://`` URIs
        against it and its parents); MJCF resolves its own ``meshdir`` and includes.
    hand_file : str, Path or HandFile, optional
        A YAML hand file (see :mod:`handsdvi.devices.hands.handfile`) or its validated content.

    Returns
    -------
    ImportedHand
        The compiled model with servos, couplings and fingertip sites, and its description.

    Raises
    ------
    ModelError
        The file is missing or neither URDF nor MJCF; the model has no movable joint, no
        kinematic leaf, a moving link without mass, a mimic loop or a mimic of a non-movable
        joint; the hand file is invalid or names a joint, body or site the model lacks. Each
        message says what was expected and what to add to the hand file.
    """
    mt = read_model_text(path)
    origin = str(mt.path)
    if isinstance(hand_file, HandFile):
        hf = hand_file
    elif hand_file is not None:
        hf = read_hand_file(hand_file)
    else:
        hf = HandFile()
    mj = _mujoco()
    mimics: list[DeclaredCoupling] = []
    fixed: list[str] = []
    if mt.kind == "urdf":
        info = urdf_info(mt.root, origin)
        spec = _parse(mj, prepare_urdf(mt.root, mt.path.parent), None, origin)
        spec.option.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
        fixed = [j for j, t in info.joint_types.items() if t not in MOVABLE_URDF_TYPES]
        mimics = [
            DeclaredCoupling(m.joint, m.leader, m.multiplier, m.offset, "URDF <mimic>")
            for m in info.mimics
        ]
        name = str(mt.root.get("name") or mt.path.stem)
    else:
        spec = _parse(mj, None, mt.path, origin)
        name = str(mt.root.get("model") or mt.path.stem)
    return build_hand(
        spec,
        source=origin,
        name=hf.name or name,
        hand_file=hf,
        urdf=mt.kind == "urdf",
        mimics=mimics,
        fixed_joints=fixed,
    )


def _hand_joints(
    joint_names: Sequence[str], joint_types: Sequence[int], hf: HandFile, origin: str
) -> tuple[list[str], dict[str, str], list[str]]:
    """Order the hand joints; return them, the non-hand joints with reasons, and warnings."""
    warn: list[str] = []
    movable = [j for j, t in zip(joint_names, joint_types, strict=True) if t in (_HINGE, _SLIDE)]
    others = {
        j: ("a free joint" if t == 0 else "a ball joint")
        for j, t in zip(joint_names, joint_types, strict=True)
        if t not in (_HINGE, _SLIDE)
    }
    for key, listed in (("joints", hf.joints or ()), ("ignore_joints", hf.ignore_joints)):
        missing = [j for j in listed if j not in movable]
        if missing:
            raise ModelError(
                f"{hf.origin}: `{key}` names {missing}, which {origin} does not have as movable "
                f"joints; expected names from {movable}. Fix `{key}` in the hand file."
            )
    ignored = set(hf.ignore_joints)
    hand = [j for j in (hf.joints or ()) if j not in ignored]
    rest = [j for j in movable if j not in hand and j not in ignored]
    if hf.joints is not None and rest:
        warn.append(
            f"joints {rest} are not in the hand file's `joints`; they follow in model order "
            "(add them to `joints` or `ignore_joints`)."
        )
    hand += rest
    if others:
        warn.append(
            f"joints {sorted(others)} are free or ball joints: not hand joints (kinematics holds "
            "them at qpos0)."
        )
    non_hand = {**others, **{j: "ignored by the hand file" for j in ignored}}
    if not hand:
        raise ModelError(
            f"{origin} has no movable joint (revolute, continuous or prismatic; MJCF hinge or "
            f"slide) to make a hand of{' after ignore_joints' if ignored else ''}. Expected at "
            "least one: a hand file cannot add joints, so check that this is the hand's model "
            "(not a fixed-joint export), or remove joints from `ignore_joints`."
        )
    return hand, non_hand, warn


def _merge_declared(
    declared: dict[str, DeclaredCoupling],
    mimics: Sequence[DeclaredCoupling],
    hf: HandFile,
    joints: Sequence[str],
    non_hand: Mapping[str, str],
    jid: Mapping[str, int],
    origin: str,
    warn: list[str],
) -> None:
    """Add URDF mimics and the hand file's couplings to the model's declared couplings."""
    for m in mimics:
        if m.joint not in jid or m.joint in non_hand:
            warn.append(f"the <mimic> of {m.joint!r} is ignored: it is not a movable hand joint.")
            continue
        held = declared.get(m.joint)
        if (  # MuJoCo 4 turns <mimic> into the same joint equality: keep that one
            held is not None
            and held.leader == m.leader
            and abs(held.multiplier - m.multiplier) < 1e-12
            and abs(held.offset - m.offset) < 1e-12
        ):
            declared[m.joint] = DeclaredCoupling(
                held.joint, held.leader, held.multiplier, held.offset, _HELD_MIMIC
            )
        else:
            declared[m.joint] = m
    for c in hf.couplings:
        for role, jn in (("joint", c.joint), ("leader", c.leader)):
            if jn is not None and jn not in joints:
                raise ModelError(
                    f"{hf.origin}: `couplings` {role} {jn!r} is not a movable hand joint of "
                    f"{origin}; expected one of {list(joints)}. Fix the hand file's `couplings`."
                )
        if c.leader is None:
            declared.pop(c.joint, None)
        else:
            declared[c.joint] = DeclaredCoupling(
                c.joint, c.leader, c.multiplier, c.offset, "the hand file"
            )


def _limits(
    model: Any, jids: Sequence[int], names: Sequence[str], hf: HandFile
) -> tuple[FloatArray, list[str]]:
    lim = np.empty((len(jids), 2))
    unlimited = []
    for i, (j, n) in enumerate(zip(jids, names, strict=True)):
        if n in hf.limits:
            lim[i] = hf.limits[n]
        elif model.jnt_limited[j]:
            lim[i] = model.jnt_range[j]
        else:
            lim[i] = _UNLIMITED_HINGE if model.jnt_type[j] == _HINGE else _UNLIMITED_SLIDE
            unlimited.append(n)
    warn = []
    if unlimited:
        warn.append(
            f"joints {unlimited} have no limits; assumed [-pi, pi] rad (hinges) or [-0.1, 0.1] m "
            "(slides) for their servo ranges. Give `limits` in the hand file."
        )
    return lim, warn


def build_hand(
    spec: Any,
    *,
    source: str,
    name: str,
    hand_file: HandFile,
    urdf: bool = False,
    mimics: Sequence[DeclaredCoupling] = (),
    fixed_joints: Sequence[str] = (),
    transmission: Transmission | None = None,
) -> ImportedHand:
    """Analyse, augment and compile a parsed hand model (the core of :func:`load_hand`).

    Parameters
    ----------
    spec : mujoco.MjSpec
        The parsed model; edited in place.
    source : str
        Where it came from (messages, :attr:`ImportedHand.source`).
    name : str
        Hand name.
    hand_file : HandFile
        Validated hand file content (``HandFile()`` for none).
    urdf : bool, optional
        The spec came from a URDF (contact parameters are then set).
    mimics : sequence of DeclaredCoupling, optional
        URDF ``<mimic>`` couplings (MuJoCo drops them).
    fixed_joints : sequence of str, optional
        URDF fixed joints (for messages about mimics that name them).
    transmission : Transmission, optional
        Keep the model's own actuation instead of adding servos and couplings (then nothing is
        added to the spec).

    Returns
    -------
    ImportedHand

    Raises
    ------
    ModelError
        See :func:`load_hand`.
    """
    mj = _mujoco()
    hf = hand_file
    origin = source
    if hf.min_link_mass is not None:
        spec.compiler.boundmass = hf.min_link_mass
        spec.compiler.boundinertia = hf.min_link_mass * 1e-4  # a 1 cm radius of gyration
    model0 = _compile(spec, origin, hf)
    warn: list[str] = []

    # ---------------------------------------------------------------- joints and limits
    jnames = names(model0, mj, mj.mjtObj.mjOBJ_JOINT, model0.njnt)
    unnamed = [i for i, n in enumerate(jnames) if not n]
    if unnamed:
        raise ModelError(
            f"{origin}: joints {unnamed} have no name; expected every joint to be named so that "
            "couplings and servos can refer to it. Name them in the model."
        )
    joints, non_hand, w = _hand_joints(jnames, [int(t) for t in model0.jnt_type], hf, origin)
    warn += w
    non_hand = {**non_hand, **{j: "a fixed joint" for j in fixed_joints}}
    jid = {n: i for i, n in enumerate(jnames)}
    hand_jids = [jid[j] for j in joints]
    lim, w = _limits(model0, hand_jids, joints, hf)
    warn += w
    for j in (*hf.limits,):
        if j not in jid:
            raise ModelError(
                f"{hf.origin}: `limits` names joint {j!r}, which the model does not have; "
                f"expected one of {joints}."
            )

    # ---------------------------------------------------------------- couplings
    declared, eq_ids, w = model_equalities(model0, mj, jnames)
    warn += w
    _merge_declared(declared, mimics, hf, joints, non_hand, jid, origin, warn)
    overrides: dict[str, tuple[float, float]] = {}
    if transmission is None:
        cm = resolve_couplings(joints, declared, non_hand)
        if hf.detect_couplings:
            named = {c.joint for c in hf.couplings} | {c.leader for c in hf.couplings}
            cand = [j for j in cm.independent if j not in named]
            rows = [joints.index(j) for j in cand]
            facts = joint_facts(model0, mj, cand, [jid[j] for j in cand], lim[rows])
            for lead, fol in mirrored_pairs(facts):
                declared[fol] = DeclaredCoupling(fol, lead, -1.0, 0.0, "a guess")
                warn.append(
                    f"coupling guessed: {fol!r} = -{lead!r} (sibling joints with mirrored, "
                    "one-sided ranges, like the Barrett hand's spread). Set `couplings` or "
                    "`detect_couplings: false` in the hand file to change it."
                )
            cm = resolve_couplings(joints, declared, non_hand)
        if fix_mirrored_mimics(declared, cm.couplings, lim, joints, warn):
            cm = resolve_couplings(joints, declared, non_hand)
        C, d, couplings, independent = cm.C, cm.d, cm.couplings, cm.independent
        ctrl, overrides, w = actuation_ranges(C, d, lim, joints, independent)
        warn += w
    else:
        C, d, independent = transmission.C, transmission.d, ()
        ctrl = transmission.actuation_range
        couplings = tuple(
            Coupling(j, transmission.actuators[k], float(C[i, k]), float(d[i]))
            for i, j in enumerate(joints)
            for k in range(C.shape[1])
            if C[i, k] != 0.0
        )
    held = ("model equality", _HELD_MIMIC)  # enforced by an equality of the model, as declared
    replaced_eqs = {
        j: e for j, e in eq_ids.items() if declared.get(j) is None or declared[j].source not in held
    }

    # ---------------------------------------------------------------- fingertips and palm
    data0 = mj.MjData(model0)
    mj.mj_kinematics(model0, data0)
    if hf.fingers is not None:
        tips = tips_from_hand_file(model0, mj, data0, hand_jids, hf.fingers)
    else:
        tips, w = guess_tips(model0, mj, data0, hand_jids, origin)
        warn += w
    body_names = names(model0, mj, mj.mjtObj.mjOBJ_BODY, model0.nbody)
    if hf.palm is not None:
        palm = lookup(model0, mj, mj.mjtObj.mjOBJ_BODY, hf.palm)
        if palm < 0:
            raise missing_name_error("body", hf.palm, "palm", model0, mj)
    else:
        palm = guess_palm(model0, tips.bodies, hand_jids)
        warn.append(
            f"palm guessed: {body_names[palm]!r}, the body the fingers branch from (fingertip "
            "positions are in its frame). Set `palm` in the hand file to change it."
        )

    if transmission is not None:
        model, mjcf = model0, spec.to_xml()
        act_names = list(transmission.actuators)
        act_joints = list(transmission.actuator_joints)
        site_names = [s or "" for s in tips.sites]
        servo = False
    else:
        act_names, site_names, servo, w = augment_spec(
            spec,
            mj,
            model0,
            joints=joints,
            hand_jids=hand_jids,
            C=C,
            d=d,
            couplings=couplings,
            independent=independent,
            ctrl=ctrl,
            tips=tips,
            palm=palm,
            hf=hf,
            urdf=urdf,
            eq_ids=eq_ids,
            replaced_eqs=replaced_eqs,
            limits={**hf.limits, **overrides},
        )
        warn += w
        act_joints = list(independent)
        model = _compile(spec, origin, hf)
        try:
            mjcf = spec.to_xml()
        except ValueError as e:  # pragma: no cover - MuJoCo cannot write some specs
            mjcf = ""
            warn.append(f"MuJoCo could not write the model as MJCF ({e}); `mjcf` is empty.")
    return ImportedHand(
        name=name,
        source=source,
        model=model,
        mjcf=mjcf,
        joint_names=joints,
        actuator_names=act_names,
        actuator_joints=act_joints,
        C=C,
        d=d,
        couplings=couplings,
        limits=lim,
        actuation_range=ctrl,
        ctrl_range=ctrl if transmission is None else transmission.ctrl_range,
        servo=servo,
        finger_names=tips.names,
        human_fingers=tips.humans,
        fingertip_sites=site_names,
        fingertip_bodies=[body_names[b] for b in tips.bodies],
        palm_body=body_names[palm],
        warnings=warn,
    )
