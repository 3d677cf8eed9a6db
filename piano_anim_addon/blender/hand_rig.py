"""One armature per hand, built from ``assets.hand_geometry`` (the one source of hand
geometry), following the paper's hand model (Zhu et al. 2012, section 4, figure 6):
16 joints, 27 DOF per hand.

Bones (Rigify / human meta-rig names; ``s`` is ``R`` or ``L``):
    ``hand.s``                      the wrist, root bone, 6 DOF: location + XYZ rotation.
                                    Its rest axes are the world axes (x across the keys,
                                    y along them, z up) on both hands, so its pose
                                    ``location`` is the wrist position in armature space.
    ``palm.01.s`` .. ``palm.04.s``  metacarpals of index .. little finger, rigid (0 DOF).
    ``thumb.01.s`` .. ``thumb.03.s``  thumb metacarpal (CMC, 3 DOF: x y z), proximal
                                    phalanx (MCP, x), distal phalanx (IP, x).
    ``f_index.01.s`` .. ``.03.s``,  ``f_middle.*``, ``f_ring.*``, ``f_pinky.*``:
                                    proximal (MCP, 2 DOF: x flexion, z deviation), middle
                                    (PIP, x), distal (DIP, x) phalanges. The tail of each
                                    ``.03`` bone is the finger's pad (key contact point).
    ``f_index.spread.s`` ..         the MCP's z (side-to-side) turn, a bone of its own:
                                    parent of ``.01`` (not connected, same head, same
                                    axes), child of the metacarpal, not deforming. The
                                    MCP's rotation is this bone's z then ``.01``'s x,
                                    Rz @ Rx, exactly the XYZ Euler (x, 0, z) of the joint.
    ``thumb.spread.s``              the same for the thumb's CMC: its z and y turns
                                    (child of ``hand.s``), then ``thumb.01``'s x:
                                    (Rz @ Ry) @ Rx, the XYZ Euler (x, y, z) of the joint.
    ``ik.<finger>.s``               IK target (e.g. ``ik.f_index.R``), no parent: its head
                                    is where the pad goes; pose ``location`` is an offset
                                    from its rest position in armature axes.
    ``pole.<finger>.s``             IK pole, child of ``hand.s``, above the finger.
    ``shoulder.s``, ``upper_arm.s``, ``forearm.s``   the arm (not one of the 27 DOF,
                                    ``assets.pianist``): ``shoulder.s`` from the shoulder
                                    joint in to the sternum, no parent, moved only by
                                    its Limit Distance (``"Reach"``: within reach of the
                                    wrist, the torso leaning to the keyboard's ends);
                                    ``upper_arm.s`` (ball joint) from the shoulder joint
                                    to the elbow; ``forearm.s`` (hinge: x flexion within
                                    ``pianist.ELBOW_FLEX``) from the elbow to the wrist.
                                    ``forearm.s`` has the IK constraint ``"IK"`` (chain
                                    2) whose target is the animated ``hand.s`` (its
                                    head, the wrist) and whose pole is ``pole.arm.s``
                                    (child of ``shoulder.s``, out and down): the arm
                                    follows the hand, the hand's pose is its own.
Every chain bone has rotation_mode XYZ and the hand_geometry convention: +x flexion, z
side-to-side (right hand: +z towards the little finger; left hand mirrored), y axial.
Locked axes are locked three ways: ``lock_rotation``, ``lock_ik_*`` and a Limit Rotation
constraint (``"Limits"``, local space, also holding the free axes' limits); the free axes
have IK limits (``use_ik_limit_*``, ``ik_min_*``/``ik_max_*``). The ``.03`` bone carries the
IK constraint ``"IK"`` (chain_count 3, or 4 with a spread bone; target ``ik.*``, no stretch); blend IK with FK
through its ``influence`` (strike/hold/release = 1, in between = 0).

Poles: every finger has a ``pole.*`` bone and its IK constraint has ``pole_subtarget``
and ``pole_angle`` (-90 deg: no twist at rest) filled in, but ``pole_target`` is left
empty. Measured: with the pole connected, Blender's (legacy) IK applies the pole as a
twist of the chain root that ignores ``lock_ik_y``; the MCP then turned up to 70 deg
about its locked axis and pads missed reachable targets by 2-3 cm. Without it the
locked hinges already fix the finger's bending plane, and IK reaches within 0.001 mm.

Why the spread bone: Blender's (legacy) IK treats a bone free about X and Z as a swing
(intern/iksolver IK_QSwingSegment) and clamps it to an ellipse per quadrant in the swing
quaternion's x and z (semi-axes sin(limit / 2)), not to the rectangle of the Euler
limits: an extended finger turned sideways (MCP near both limits, which posing allows)
was measured 3 mm short of its target. Two one-axis bones are two revolute IK segments,
each clamped to its own range, so the rig's IK holds the same rectangle as posing and
the ``Limits`` constraints. The thumb's CMC as one 3-DOF bone was a swing cone plus a
twist: with x and z near their limits together (a thumb passing under, or stretched
along the keys) the cone clamped it and the twist ran to its limit, the pad 2-6 mm short
of reachable targets and into its key. Its spread bone is free about Y and Z, which the
solver makes a hinge about Z with a twist about Y (IK_QElbowSegment: Rz @ Ry, each clamped
to its own range), and ``thumb.01`` a revolute X: the same rectangle again.
FK (IK influence 0) uses the Euler channels, clamped by the ``Limits`` constraint.

Generation is staged as in Rigify (bones by name; one edit-mode session per armature):
``_generate_bones`` (edit mode) -> ``_configure_bones`` (pose: modes, locks, IK limits)
-> ``_rig_bones`` (constraints).
"""

from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..assets import hand_geometry as hg
from ..assets import pianist
from ..assets.hand_geometry import NATURAL_CURL
from ..assets.hand_size import hand_size as _hand_size
from .objects import new_object

IK_NAME = "IK"
SHOULDER, UPPER_ARM, FOREARM = "shoulder", "upper_arm", "forearm"
ARM_POLE = "pole.arm"
REACH_NAME = "Reach"  # the shoulder's Limit Distance to the wrist
ARM_BONES = (SHOULDER, UPPER_ARM, FOREARM)
ARM_POLE_ANGLE = -np.pi / 2  # the elbow in the plane of shoulder, wrist and pole
LIMITS_NAME = "Limits"
SPREAD = "spread"  # name part of a base joint's bone for its turns other than x (spread_bone)
POLE_DISTANCE = 0.06  # m at the reference size, above the middle of the finger


def ik_bone(rig_name, side):
    return f"ik.{rig_name}.{side}"


def pole_bone(rig_name, side):
    return f"pole.{rig_name}.{side}"


def spread_bone(finger, side):
    """Name of the spread bone of a ``hand_geometry.FingerGeometry``: its base joint's
    turns other than x (an MCP's z, the thumb's CMC y and z); None for a one-axis joint."""
    limits = finger.joints[0].limits
    return f"{finger.rig_name}.{SPREAD}.{side}" if "z" in limits and len(limits) > 1 else None


def joint_bones(finger, side):
    """Per joint of a finger's chain, base to tip: the bones that turn it, each as (name,
    XYZ Euler channels it takes, its free axes' limits). One bone with all three channels,
    or for a split base joint its spread bone (z, and the thumb's y) and its ``.01`` bone (x)."""
    spread = spread_bone(finger, side)
    out = []
    for i, joint in enumerate(finger.joints):
        name = f"{joint.bone}.{side}"
        if i == 0 and spread:
            turns = {a: lim for a, lim in sorted(joint.limits.items()) if a != "x"}
            channels = tuple("xyz".index(a) for a in turns)
            out.append([(spread, channels, turns), (name, (0,), {"x": joint.limits["x"]})])
        else:
            out.append([(name, (0, 1, 2), joint.limits)])
    return out


def joint_parent(pb):
    """The pose bone a chain joint turns relative to: the parent, or for a ``.01`` bone
    under a spread bone, the spread bone's parent (the two bones make one joint)."""
    parent = pb.parent
    if parent is not None and parent.name.split(".")[-2:-1] == [SPREAD]:
        return parent.parent
    return parent


@dataclass
class HandRig:
    side: str
    armature: object  # the armature object
    geometry: object  # assets.hand_geometry.HandGeometry

    @property
    def wrist(self) -> str:
        return f"{hg.WRIST_BONE}.{self.side}"

    def chain(self, finger: int) -> tuple:
        """Names of the three chain bones of finger 1..5, base to tip (one per joint;
        the MCP's spread bone is ``spread_bone``)."""
        return tuple(f"{b}.{self.side}" for b in self.geometry.finger(finger).bones)

    def spread_bone(self, finger: int):
        """The bone holding the base joint's side-to-side turn (and the thumb's CMC twist)."""
        return spread_bone(self.geometry.finger(finger), self.side)

    def joint_bones(self, finger: int):
        """``joint_bones`` of finger 1..5 of this hand."""
        return joint_bones(self.geometry.finger(finger), self.side)

    def tip_bone(self, finger: int) -> str:
        return self.chain(finger)[-1]

    def ik_target(self, finger: int) -> str:
        return ik_bone(self.geometry.finger(finger).rig_name, self.side)

    def ik_constraint(self, finger: int):
        return self.armature.pose.bones[self.tip_bone(finger)].constraints[IK_NAME]

    def set_ik_influence(self, finger: int, influence: float):
        self.ik_constraint(finger).influence = influence

    def fingertip_world(self, finger: int, depsgraph=None) -> np.ndarray:
        """Evaluated world position of the pad (tail of the ``.03`` bone)."""
        return fingertip_world(self.armature, self.tip_bone(finger), depsgraph)

    def fingertips_world(self, depsgraph=None) -> np.ndarray:
        """(5, 3) evaluated world pad positions, thumb first."""
        return np.array([self.fingertip_world(i, depsgraph) for i in range(1, 6)])

    def place_ik_target(self, finger: int, world_point):
        """Move finger's IK target so its head (where the pad goes) is at world_point."""
        place_bone_head(self.armature, self.ik_target(finger), world_point)


def elbow_rest_flex(arm_obj, side) -> float:
    """The elbow's flexion at rest (radians): the angle between the upper arm and the
    forearm bones (0 = straight)."""
    a, b = (arm_obj.data.bones[f"{name}.{side}"] for name in (UPPER_ARM, FOREARM))
    a, b = np.array(a.tail_local - a.head_local), np.array(b.tail_local - b.head_local)
    return float(np.arccos(np.clip(a.dot(b) / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0)))


def _evaluated(obj, depsgraph):
    depsgraph = depsgraph or bpy.context.evaluated_depsgraph_get()
    return obj.evaluated_get(depsgraph)


def fingertip_world(arm_obj, bone_name, depsgraph=None) -> np.ndarray:
    ev = _evaluated(arm_obj, depsgraph)
    return np.array(ev.matrix_world @ ev.pose.bones[bone_name].tail)


def local_euler_deg(arm_obj, bone_name, depsgraph=None) -> dict:
    """A pose bone's evaluated rotation relative to its rest pose in its parent (for a
    ``.01`` bone: its joint's, see ``joint_parent``), as Blender XYZ Euler angles in
    degrees (what ``rotation_euler`` would hold in FK)."""
    ev = _evaluated(arm_obj, depsgraph)
    pb = ev.pose.bones[bone_name]
    rest = pb.bone.matrix_local
    above = joint_parent(pb)
    if above is not None:
        rest = above.bone.matrix_local.inverted() @ rest
        parent = above.matrix
    else:
        parent = Matrix.Identity(4)
    local = (parent @ rest).inverted() @ pb.matrix
    e = local.to_euler("XYZ")
    return {a: float(np.degrees(v)) for a, v in zip("xyz", e)}


def head_locations(arm_obj, bone_name, points_world) -> np.ndarray:
    """Pose ``location`` values (n, 3) that put a parentless bone's head at each of
    ``points_world`` (n, 3, world)."""
    rest = arm_obj.data.bones[bone_name].matrix_local
    inv_obj = np.array(arm_obj.matrix_world.inverted())
    p = np.asarray(points_world, dtype=np.float64)
    p_arm = p @ inv_obj[:3, :3].T + inv_obj[:3, 3]
    r = np.array(rest.to_3x3())
    return (p_arm - np.array(rest.translation)) @ r  # r^T (p - head), row-wise


def place_bone_head(arm_obj, bone_name, world_point):
    """Set a parentless pose bone's location so its head lands on world_point."""
    arm_obj.pose.bones[bone_name].location = head_locations(arm_obj, bone_name, [world_point])[0]


# --- stage 1: bones (edit mode) ---------------------------------------------------------
def _generate_bones(arm_obj, geo):
    s, k = geo.side, geo.scale
    eb = arm_obj.data.edit_bones

    def new(name, head, tail, roll_z, parent=None, connect=False, deform=True):
        b = eb.new(f"{name}.{s}" if not name.endswith(f".{s}") else name)
        b.head, b.tail = Vector(head), Vector(tail)
        b.align_roll(Vector(roll_z))
        if parent is not None:
            b.parent = eb[parent]
            b.use_connect = connect
        b.use_deform = deform
        return b.name

    hand = new(hg.WRIST_BONE, (0, 0, 0), (0, 0.07 * k, 0), (0, 0, 1))
    # the arm: Z axes towards the inside of the elbow's bend, so +x flexes the elbow
    sternum, shoulder, elbow, wrist, pole = pianist.arm_rest(k, s)
    bend = pianist.unit(np.cross(np.cross(wrist - elbow, shoulder - elbow), wrist - elbow))
    root = new(SHOULDER, shoulder, sternum, (0, 0, 1))
    upper = new(UPPER_ARM, shoulder, elbow, bend, root)
    new(FOREARM, elbow, wrist, bend, upper, connect=True)
    new(ARM_POLE, pole, pole + (0, 0, 0.02 * k), (0, 1, 0), root, deform=False)
    for f in geo.fingers:
        d, n = np.array(f.direction), np.array(f.dorsal)
        palmar = tuple(-n)
        parent = hand
        if f.metacarpal_bone:
            parent = new(f.metacarpal_bone, f.metacarpal_start, f.base, (0, 0, -1), hand)
        joints = np.asarray(f.base) + np.outer(np.r_[0, np.cumsum(f.chain_lengths)], d)
        spread = spread_bone(f, s)
        if spread:  # half the proximal's length, only to be seen and picked
            parent = new(
                spread,
                joints[0],
                (joints[0] + joints[1]) / 2,
                palmar,
                parent,
                connect=bool(f.metacarpal_bone),
                deform=False,
            )
        for i, bone in enumerate(f.bones):
            parent = new(
                bone,
                joints[i],
                joints[i + 1],
                palmar,
                parent,
                connect=bool(i > 0 or (f.metacarpal_bone and not spread)),
            )
        tip = joints[-1]
        new(ik_bone(f.rig_name, s), tip, tip + 0.012 * k * d, palmar, deform=False)
        mid = joints[1]
        pole = mid + POLE_DISTANCE * k * n
        new(pole_bone(f.rig_name, s), pole, pole + 0.01 * k * d, palmar, hand, deform=False)


# --- stage 2: pose bone settings ---------------------------------------------------------
def _moving_bones(f, side):
    """(name, free axes' limits) of every bone of a finger's IK chain, base to tip."""
    return [(name, limits) for bones in joint_bones(f, side) for name, _, limits in bones]


def _configure_bones(arm_obj, geo):
    pbs = arm_obj.pose.bones
    for pb in pbs:
        pb.rotation_mode = "XYZ"
        pb.lock_scale = (True, True, True)
    wrist = pbs[f"{hg.WRIST_BONE}.{geo.side}"]
    wrist.lock_location = (False, False, False)
    wrist.lock_rotation = (False, False, False)
    # the arm is moved by its constraints only (locked in the UI): IK turns it
    for name in ARM_BONES + (ARM_POLE,):
        pb = pbs[f"{name}.{geo.side}"]
        pb.lock_location = pb.lock_rotation = (True, True, True)
    fore = pbs[f"{FOREARM}.{geo.side}"]
    fore.ik_stretch = pbs[f"{UPPER_ARM}.{geo.side}"].ik_stretch = 0.0
    fore.lock_ik_y = fore.lock_ik_z = True
    fore.use_ik_limit_x = True
    lo, hi = np.radians(pianist.ELBOW_FLEX) - elbow_rest_flex(arm_obj, geo.side)
    fore.ik_min_x, fore.ik_max_x = lo, hi
    for f in geo.fingers:
        if f.metacarpal_bone:
            pb = pbs[geo.bone(f.metacarpal_bone)]
            pb.lock_location = pb.lock_rotation = (True, True, True)
        for name, limits in _moving_bones(f, geo.side):
            pb = pbs[name]
            pb.lock_location = (True, True, True)
            pb.lock_rotation = tuple(a not in limits for a in "xyz")
            pb.ik_stretch = 0.0
            for a in "xyz":
                locked = a not in limits
                setattr(pb, f"lock_ik_{a}", locked)
                setattr(pb, f"use_ik_limit_{a}", not locked)
                if not locked:
                    lo, hi = limits[a]
                    setattr(pb, f"ik_min_{a}", np.radians(lo))
                    setattr(pb, f"ik_max_{a}", np.radians(hi))
        for name in (ik_bone(f.rig_name, geo.side), pole_bone(f.rig_name, geo.side)):
            pbs[name].lock_rotation = (True, True, True)


# --- stage 3: constraints ------------------------------------------------------------------
def _lock_constraints(pb, rot_limits=None):
    """Enforce locks in evaluation (lock_* flags only stop the UI): a Limit Location
    at 0 and a Limit Rotation (local space) with the free axes' ranges, locked axes 0."""
    c = pb.constraints.new("LIMIT_LOCATION")
    c.name = "Lock location"
    c.owner_space = "LOCAL"
    for a in "xyz":
        setattr(c, f"use_min_{a}", True)
        setattr(c, f"use_max_{a}", True)
    c = pb.constraints.new("LIMIT_ROTATION")
    c.name = LIMITS_NAME
    c.owner_space = "LOCAL"
    c.euler_order = "XYZ"
    for a in "xyz":
        lo, hi = (rot_limits or {}).get(a, (0.0, 0.0))
        setattr(c, f"use_limit_{a}", True)
        setattr(c, f"min_{a}", np.radians(lo))
        setattr(c, f"max_{a}", np.radians(hi))


def _rig_bones(arm_obj, geo, pole_angle):
    pbs = arm_obj.pose.bones
    for f in geo.fingers:
        if f.metacarpal_bone:
            _lock_constraints(pbs[geo.bone(f.metacarpal_bone)])
    wrist = f"{hg.WRIST_BONE}.{geo.side}"
    c = pbs[f"{SHOULDER}.{geo.side}"].constraints.new("LIMIT_DISTANCE")
    c.name = REACH_NAME
    c.target, c.subtarget = arm_obj, wrist
    c.limit_mode = "LIMITDIST_INSIDE"
    c.distance = pianist.REACH_SHARE * (pianist.UPPER_ARM_LENGTH + pianist.FOREARM_LENGTH) * geo.scale
    ik = pbs[f"{FOREARM}.{geo.side}"].constraints.new("IK")
    ik.name = IK_NAME
    ik.target, ik.subtarget = arm_obj, wrist
    ik.pole_target, ik.pole_subtarget = arm_obj, f"{ARM_POLE}.{geo.side}"
    ik.pole_angle = ARM_POLE_ANGLE
    ik.chain_count = 2
    ik.use_tail = True
    ik.use_stretch = False
    for f in geo.fingers:
        for name, limits in _moving_bones(f, geo.side):
            _lock_constraints(pbs[name], limits)
        # the IK constraint comes after the tip's Limit Rotation, so the IK result wins over
        # the FK limits (the IK limits hold it)
        tip = pbs[geo.bone(f.joints[-1].bone)]
        ik = tip.constraints.new("IK")
        ik.name = IK_NAME
        ik.target = arm_obj
        ik.subtarget = ik_bone(f.rig_name, geo.side)
        # The pole is prepared but not connected (pole_target stays None): see the
        # module docstring. Set ik.pole_target = arm_obj to try it.
        ik.pole_subtarget = pole_bone(f.rig_name, geo.side)
        ik.pole_angle = pole_angle
        ik.chain_count = len(_moving_bones(f, geo.side))
        ik.use_tail = True
        ik.use_stretch = False
        ik.iterations = 500


POLE_ANGLE = -np.pi / 2


def build_hand_rig(collection, side="R", hand_size="M", name=None) -> HandRig:
    """Create ``Hand.<side>`` (armature object at the world origin) in ``collection``."""
    geo = hg.hand_geometry(_hand_size(hand_size), side)
    name = name or f"Hand.{geo.side}"
    data = bpy.data.armatures.new(name)
    data["piano_anim"] = True
    data.display_type = "OCTAHEDRAL"
    obj = new_object(name, data, collection)
    obj["hand_side"] = geo.side
    obj["hand_span_cm"] = _hand_size(hand_size).span_cm
    obj["hand_scale"] = geo.scale
    view_layer = bpy.context.view_layer
    prev_active = view_layer.objects.active
    view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        _generate_bones(obj, geo)
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
    view_layer.objects.active = prev_active
    _configure_bones(obj, geo)
    _rig_bones(obj, geo, POLE_ANGLE)
    return HandRig(geo.side, obj, geo)


# --- posing helpers used by the scene and by later stages ---------------------------------
# The relaxed playing curl (the IK solver's start pose and the FK pose of fingers that
# are not on a key) is ``assets.hand_geometry.NATURAL_CURL``, shared with posing.


def set_wrist(rig: HandRig, location, rotation_deg=(0.0, 0.0, 0.0)):
    """Wrist position (armature space = world with the armature at the origin) and its
    XYZ Euler rotation in degrees about the world axes (right-hand convention; the left
    hand takes mirrored numbers, see assets.hand_geometry)."""
    pb = rig.armature.pose.bones[rig.wrist]
    pb.location = location
    pb.rotation_euler = [np.radians(a) for a in rotation_deg]


def set_fk(rig: HandRig, finger: int, angles):
    """FK rotations of one finger chain (list of three dicts of Euler degrees, in this
    hand's own convention), clamped to the joint limits."""
    f = rig.geometry.finger(finger)
    pbs = rig.armature.pose.bones
    for bones, ang in zip(rig.joint_bones(finger), hg.clamp_angles(f, angles)):
        euler = np.radians([ang.get(a, 0.0) for a in "xyz"])
        for name, channels, _ in bones:
            pbs[name].rotation_euler = [euler[i] if i in channels else 0.0 for i in range(3)]


def natural_curl(side: str, finger: int) -> list:
    angles = [dict(a) for a in NATURAL_CURL[finger]]
    return angles if side == "R" else [hg.mirror_angles(a) for a in angles]


def _rotation_matrix(rotation_deg):
    return hg.euler_matrix(dict(zip("xyz", rotation_deg)))


PAD_WEIGHTS = (2.0, 1.0, 2.0, 1.0, 1.0)  # of wrist_for_pads, thumb first


def wrist_for_pads(geo, pads, rotation_deg):
    """Wrist location that puts the pads of a hand in the natural curl as close as
    possible (least squares weighted by PAD_WEIGHTS) to ``pads`` (5x3, world, thumb
    first) with the wrist rotated by ``rotation_deg``."""
    r = _rotation_matrix(rotation_deg)
    pads = np.asarray(pads, float)
    offs = []
    for i in range(1, 6):
        tip = hg.forward_kinematics(geo.finger(i), natural_curl(geo.side, i))[-1]
        offs.append(pads[i - 1] - r @ tip)
    w = np.asarray(PAD_WEIGHTS, float)
    return (np.asarray(offs) * w[:, None]).sum(0) / w.sum()


def pose_on_pads(rig: HandRig, pads, rotation_deg, wrist=None, fk=True):
    """Natural hand pose with the five pads on ``pads`` (world, thumb first): wrist and
    FK start pose from ``solve_hand_pose`` (or the natural curl with the wrist at
    ``wrist``), IK targets on the pads, IK influence 1. ``fk=False`` keeps the current
    FK rotations as the IK start pose. Returns the wrist location."""
    if wrist is None:
        wrist, angles, _ = solve_hand_pose(rig.geometry, pads, rotation_deg)
    else:
        angles = {i: natural_curl(rig.side, i) for i in range(1, 6)}
    for i in range(1, 6):
        if fk:
            set_fk(rig, i, angles[i])
    set_wrist(rig, wrist, rotation_deg)
    for i in range(1, 6):
        rig.place_ik_target(i, pads[i - 1])
        rig.set_ik_influence(i, 1.0)
    return wrist


def solve_hand_pose(geo, pads, rotation_deg, curl_weight=0.03, iterations=60):
    """Wrist location and FK angles that put the five pads on ``pads`` (world, thumb
    first) with the wrist rotated by ``rotation_deg``, staying close to the natural
    curl: bounded (projected) Levenberg-Marquardt on assets.hand_geometry's forward
    kinematics, numpy only. Residuals are pad errors in mm plus ``curl_weight`` x the
    deviation from the natural curl in degrees.
    Returns (wrist (3,), {finger: [dict, dict, dict]}, max pad error in m)."""
    r = _rotation_matrix(rotation_deg)
    pads = np.asarray(pads, float)
    fingers = [geo.finger(i) for i in range(1, 6)]
    layout, x0, lo, hi = [], [], [], []  # layout: (finger index 0-4, joint, axis)
    for fi, f in enumerate(fingers):
        nat = natural_curl(geo.side, f.finger)
        for j, joint in enumerate(f.joints):
            for a in "xyz":
                if a in joint.limits:
                    l, h = joint.limits[a]
                    layout.append((fi, j, a))
                    x0.append(float(np.clip(nat[j].get(a, 0.0), l, h)))
                    lo.append(l)
                    hi.append(h)
    nat0, lo, hi = np.array(x0), np.array(lo), np.array(hi)
    cols = {fi: [k for k, (g, _, _) in enumerate(layout) if g == fi] for fi in range(5)}

    def angles_of(theta, fi):
        ang = [{}, {}, {}]
        for k in cols[fi]:
            _, j, a = layout[k]
            ang[j][a] = theta[k]
        return ang

    def tip(theta, fi):
        return r @ hg.forward_kinematics(fingers[fi], angles_of(theta, fi))[-1]

    def residual(w, theta, tips):
        return np.r_[1000.0 * (tips + w - pads).ravel(), curl_weight * (theta - nat0)]

    w = np.asarray(wrist_for_pads(geo, pads, rotation_deg), float)
    theta = nat0.copy()
    n = len(theta)
    tips = np.array([tip(theta, fi) for fi in range(5)])
    res = residual(w, theta, tips)
    lam, h = 1e-3, 1e-3  # damping; finite-difference step (degrees)
    for _ in range(iterations):
        jac = np.zeros((15 + n, 3 + n))
        for fi in range(5):
            jac[3 * fi : 3 * fi + 3, :3] = 1000.0 * np.eye(3)  # d pad / d wrist
            for k in cols[fi]:
                t2 = theta.copy()
                t2[k] += h
                jac[3 * fi : 3 * fi + 3, 3 + k] = 1000.0 * (tip(t2, fi) - tips[fi]) / h
        jac[15:, 3:] = curl_weight * np.eye(n)
        g = jac.T @ res
        a = jac.T @ jac
        improved = False
        while lam < 1e8:
            step = np.linalg.solve(a + lam * np.diag(np.diag(a) + 1e-9), -g)
            w2 = w + step[:3]
            th2 = np.clip(theta + step[3:], lo, hi)
            tips2 = np.array([tip(th2, fi) for fi in range(5)])
            res2 = residual(w2, th2, tips2)
            if res2 @ res2 < res @ res:
                w, theta, tips, res = w2, th2, tips2, res2
                lam = max(lam / 3, 1e-7)
                improved = True
                break
            lam *= 4
        if not improved or np.abs(step).max() < 1e-7:
            break
    err = float(np.linalg.norm(tips + w - pads, axis=1).max())
    return w, {fi + 1: angles_of(theta, fi) for fi in range(5)}, err
