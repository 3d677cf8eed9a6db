"""The performance played by the user's own character: ``apply_to_rig``.

    the character's armature (an object of the file, or appended from FILE.blend:NAME)
    -> its hand bones (``blender.bone_map``: a preset detected, or the user's map)
    -> its hands measured (``assets.measured_hand``): the fingering and the poses are
       planned for that hand, our hands (``Hand.R`` / ``Hand.L``) built to its proportions
    -> ``performance.load`` as for our hands, with one more stage inside its rollback:
       the piano placed before the character's shoulders (or the character moved to it),
       our hands sampled at every frame and at every note's onset and end, and each of
       the character's mapped bones keyed (plain FK keys, linear, bulk API) so that it
       points where ours does; our hands are hidden, our pianist's body and bench removed.

Why this matches fingertips: the character's fingers have our hands' segment lengths
and bases (measured), so a bone turned to point along ours ends where ours ends. Each
bone's rotation is found in its own rest frame: the frame at rest with y along the bone
(joint to joint) and x the flexion axis (across the finger, from the hand's back), which
is how our bones are made; a bone's roll does not enter, so no finger twists. The wrist:
the character's hand frame (``measured_hand.hand_frame``) goes where ours does. A key's
value is the bone's pose relative to its nearest posed ancestor (bones between them, e.g.
Rigify's mechanism bones, stay at rest), the way Blender composes a pose.

Rigify-generated rigs get keys on their controls (FK finger controls, ``hand_ik``) with
the IK/FK switch at IK, so the user's layers and NLA keep working (an action already on
the armature is pushed down to the NLA); plain skeletons (metarig, Mixamo, MPFB2) get keys
on their deform bones, the arm posed by a two-bone IK solve (the elbow out and down,
``assets.pianist.ELBOW_OUT``). No constraint is added: the keys play anywhere.

Joint limits the character has are kept: a keyed bone's rotations are clamped into its
Limit Rotation constraints (local space) and its IK limits (per Euler XYZ axis of its
local rotation); a clamped finger may leave its key, so the samples clamped are counted
(``CharacterResult.clamped``) and reported.
"""

import math
from dataclasses import dataclass, field

import bpy
import numpy as np
from mathutils import Euler, Matrix

from ..assets import measured_hand as mh
from ..assets import pianist
from ..assets.hand_geometry import RIG_NAMES
from ..assets.hand_size import MAX_SPAN_CM, MIN_SPAN_CM, HandSize
from . import bone_map as bm
from . import keyframes, performance

PLACES = ("piano", "character")  # what moves so the hands reach the keys
PLACE_EMPTY = "Piano Place"  # the parent of the performance's objects when the piano moves
ACTION_SUFFIX = " Piano Performance"
INTERPOLATION_LINEAR = 1


class CharacterError(performance.PerformanceError):
    """A character the performance cannot be put on; the message says why."""


@dataclass
class CharacterResult:
    armature: object  # the character's armature object
    load: object  # performance.LoadResult
    bone_map: bm.BoneMap
    measured: mh.MeasuredHand
    placement: np.ndarray  # (4, 4) keyboard frame -> world
    place: str = "piano"  # what moved: the piano (under the Piano Place empty) or the character
    samples: int = 0
    keys: int = 0
    out_of_reach: int = 0  # samples where a plain arm could not reach our wrist
    clamped: int = 0  # bone samples turned back into the character's joint limits
    clamped_deg: float = 0.0  # the largest of those turns
    timings: dict = field(default_factory=dict)

    def limits_warning(self) -> str:
        """What the joint limits changed, for the operator's and the command line's warning."""
        if not self.clamped:
            return ""
        return (
            f"{self.clamped} bone samples clamped into the character's joint limits (up to "
            f"{self.clamped_deg:.1f} degrees): those fingers may leave their keys"
        )


# --- the armature ------------------------------------------------------------------------
def resolve_rig(rig, scene):
    """An armature object: ``rig`` itself, an object's name, or ``FILE.blend:NAME``
    (appended with the objects parented to it, linked into ``scene``)."""
    if isinstance(rig, bpy.types.Object):
        obj = rig
    elif ".blend:" in rig:
        path, _, name = rig.rpartition(":")
        obj = _append(bpy.path.abspath(path), name, scene)
    else:
        obj = bpy.data.objects.get(rig)
        if obj is None:
            raise CharacterError(f"no object named {rig!r} in the file")
    if obj.type != "ARMATURE":
        raise CharacterError(f"{obj.name!r} is not an armature (it is a {obj.type.lower()})")
    return obj


def _append(path, name, scene):
    import os

    if not os.path.isfile(path):
        raise CharacterError(f"no such .blend file: {path}")
    with bpy.data.libraries.load(path, link=False) as (src, dst):
        if name not in src.objects:
            raise CharacterError(f"{os.path.basename(path)} has no object named {name!r}")
        dst.objects = list(src.objects)
    objs = [o for o in dst.objects if o is not None]
    arm = next(o for o in objs if o.name == name or o.name.startswith(name + "."))
    keep = [o for o in objs if o is arm or _descends(o, arm)]
    bpy.data.batch_remove([o for o in objs if o not in keep])
    for o in keep:
        scene.collection.objects.link(o)
    bpy.context.view_layer.update()  # an appended object's matrix_world is identity until evaluated
    return arm


def _descends(obj, ancestor):
    while obj.parent is not None:
        if obj.parent is ancestor:
            return True
        obj = obj.parent
    return False


# --- rest geometry ---------------------------------------------------------------------------
def _rest(arm, name):
    """(4, 4) the bone's rest matrix in armature space."""
    return np.array(arm.data.bones[name].matrix_local)


def _finger_joints(arm, bmap, side):
    """(5, 4, 3) world rest points per finger: heads of the three chain bones, tail of the tip."""
    w = np.array(arm.matrix_world)
    out = []
    for f in RIG_NAMES:
        pts = [arm.data.bones[bmap.bone(f"{f}.0{k}", side)].head_local for k in (1, 2, 3)]
        pts.append(arm.data.bones[bmap.tip(f, side)].tail_local)
        out.append(np.array(pts) @ w[:3, :3].T + w[:3, 3])
    return np.array(out)


def _world_head(arm, name):
    w = np.array(arm.matrix_world)
    return w[:3, :3] @ np.array(arm.data.bones[name].head_local) + w[:3, 3]


def _hand_frame_world(arm, bmap, side):
    j = _finger_joints(arm, bmap, side)
    return mh.hand_frame(_world_head(arm, bmap.bone("hand", side)), j[1, 0], j[2, 0], j[4, 0], side)


def measure_hand(arm, bmap) -> mh.MeasuredHand:
    """Both hands of the armature at rest (world units), as one right hand."""
    hands = [mh.measure(_world_head(arm, bmap.bone("hand", s)), _finger_joints(arm, bmap, s), s) for s in bm.SIDES]
    return mh.mean(hands)


def hand_size_of(measured: mh.MeasuredHand) -> HandSize:
    span = measured.span_cm
    if not MIN_SPAN_CM <= span <= MAX_SPAN_CM:
        raise CharacterError(
            f"the character's hands measure a {span:.1f} cm span (wrist to middle fingertip "
            f"{measured.hand_length * 100:.1f} cm), outside the human {MIN_SPAN_CM:g}-{MAX_SPAN_CM:g} cm: "
            "is the armature in metres (apply its scale)?"
        )
    return HandSize(round(span, 3), measured)


# --- where the piano goes ------------------------------------------------------------------------
def _shoulder(arm, bmap, side):
    """World point of the shoulder joint: the upper arm's head."""
    name = bmap.get("upper_arm", side)
    if name is None:
        raise CharacterError(f"the bone map has no upper_arm.{side}: the piano cannot be placed before the shoulders")
    return _world_head(arm, name)


def _arm_length(arm, bmap, side):
    up, fore = bmap.get("upper_arm", side), bmap.get("forearm", side)
    if up is None or fore is None:
        return None
    s, e, w = (_world_head(arm, n) for n in (up, fore, bmap.bone("hand", side)))
    return float(np.linalg.norm(e - s) + np.linalg.norm(w - e))


def placement(arm, bmap, scale) -> np.ndarray:
    """(4, 4) keyboard frame -> world that puts our pianist's shoulders (``assets.pianist``,
    for a hand of ``scale``) on the character's, facing the way it faces (its right to the
    treble), the keys as far before its shoulders as its arms are long compared with ours."""
    sr, sl = _shoulder(arm, bmap, "R"), _shoulder(arm, bmap, "L")
    right = sr - sl
    right[2] = 0.0
    if np.linalg.norm(right) < 1e-6:
        raise CharacterError("the character's shoulders are one above the other: cannot tell where it faces")
    x = right / np.linalg.norm(right)
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    ours = (pianist.UPPER_ARM_LENGTH + pianist.FOREARM_LENGTH) * scale
    theirs = [a for a in (_arm_length(arm, bmap, s) for s in bm.SIDES) if a]
    ratio = float(np.mean(theirs)) / ours if theirs else 1.0
    mid_ours = np.array([0.0, pianist.SHOULDER[1], pianist.SHOULDER[2]]) * scale * ratio
    g = np.eye(4)
    g[:3, 0], g[:3, 1], g[:3, 2] = x, y, z
    g[:3, 3] = (sr + sl) / 2 - g[:3, :3] @ mid_ours
    return g


def _place(objs, arm, g, place, scene):
    """Move the piano (parent our objects to an empty at ``g``) or the character (by g^-1)."""
    if place == "character":
        arm.matrix_world = Matrix(np.linalg.inv(g).tolist()) @ arm.matrix_world
        return
    empty = bpy.data.objects.new(PLACE_EMPTY, None)
    empty["piano_anim"] = True
    empty.empty_display_size = 0.2
    objs.collection.objects.link(empty)
    empty.matrix_world = Matrix(g.tolist())
    for o in objs.collection.all_objects:
        if o.parent is None and o is not empty:
            o.parent = empty
    bpy.context.view_layer.update()


# --- sampling our hands ---------------------------------------------------------------------------
def _our_bones(rig):
    return [rig.wrist] + [f"{f}.{rig.side}" for f in bm.CHAIN_ROLES]


def sample_times(result):
    """Frames (sub-frames) to key: every frame of the performance, each note's onset and end."""
    fps, start = result.fps, result.frame_start
    notes = result.pipeline.performance.notes
    events = [start + n.start * fps for n in notes] + [start + n.end * fps for n in notes]
    frames = np.arange(result.frame_start, result.frame_end + 1, dtype=float)
    return np.unique(np.round(np.concatenate([frames, events]), 4))


def sample_hands(objs, frames, scene) -> dict:
    """{side: (S, 16, 4, 4)} world matrices of our wrist and 15 chain bones (``_our_bones``)
    at each frame, read from the evaluated scene."""
    out, idx = {}, {}
    for s, rig in objs.hands.items():
        names = [b.name for b in rig.armature.pose.bones]
        idx[s] = [names.index(n) for n in _our_bones(rig)]
        out[s] = np.zeros((len(frames), len(names) * 16), np.float32)
    worlds = {s: np.zeros((len(frames), 4, 4)) for s in objs.hands}
    for k, f in enumerate(frames):
        fi = math.floor(f)
        scene.frame_set(fi, subframe=float(f - fi))
        dg = bpy.context.evaluated_depsgraph_get()
        for s, rig in objs.hands.items():
            ev = rig.armature.evaluated_get(dg)
            worlds[s][k] = np.array(ev.matrix_world)
            ev.pose.bones.foreach_get("matrix", out[s][k])
    res = {}
    for s in objs.hands:
        m = out[s].reshape(len(frames), -1, 4, 4).transpose(0, 1, 3, 2)[:, idx[s]].astype(float)
        res[s] = worlds[s][:, None] @ m
    return res


# --- the character's poses ----------------------------------------------------------------------
def _frame(origin, y, n):
    """(4, 4) rotation frame at ``origin``: y along ``y``, x = n x y (the flexion axis)."""
    y = y / np.linalg.norm(y)
    x = np.cross(n, y)
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, np.cross(x, y), origin
    return m


def _offsets(arm, bmap, side, geo):
    """{bone: (4, 4) D} with (target world rest) = (canonical rest frame) @ D, for the
    hand and the 15 chain bones: a bone's world pose is then our bone's world pose @ D."""
    w = np.array(arm.matrix_world)
    hand = _hand_frame_world(arm, bmap, side)
    joints = _finger_joints(arm, bmap, side)
    out = {bmap.bone("hand", side): np.linalg.inv(hand) @ w @ _rest(arm, bmap.bone("hand", side))}
    for fi, f in enumerate(RIG_NAMES):
        n = hand[:3, :3] @ np.asarray(geo.finger(fi + 1).dorsal)
        for k in range(3):
            name = bmap.bone(f"{f}.0{k + 1}", side)
            canon = _frame(joints[fi, k], joints[fi, k + 1] - joints[fi, k], n)
            out[name] = np.linalg.inv(canon) @ w @ _rest(arm, name)
    return out


def _two_bone(s, e0, w0, wrist, pole):
    """Elbow points (N, 3) and reach flags of an arm S-E-W (armature space) whose wrist
    goes to ``wrist`` (N, 3), the elbow towards ``pole`` (3,)."""
    a, b = np.linalg.norm(e0 - s), np.linalg.norm(w0 - e0)
    sw = wrist - s
    d = np.linalg.norm(sw, axis=1)
    short = d > (a + b) * (1 - 1e-6)
    d = np.clip(d, abs(a - b) + 1e-6, (a + b) * (1 - 1e-6))
    u = sw / np.linalg.norm(sw, axis=1, keepdims=True)
    v = pole - (u @ pole)[:, None] * u
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    x = (a * a - b * b + d * d) / (2 * d)
    h = np.sqrt(np.maximum(a * a - x * x, 0.0))
    return s + x[:, None] * u + h[:, None] * v, short


def _swing(a, b):
    """(N, 3, 3) the shortest rotations taking unit vectors a (N, 3) to b (N, 3)."""
    v = np.cross(a, b)
    c = np.einsum("ni,ni->n", a, b)
    k = np.zeros((len(a), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    k -= k.transpose(0, 2, 1)
    return np.eye(3) + k + k @ k / (1 + c)[:, None, None]


def _arm_poses(arm, bmap, side, wrist, g):
    """Pose matrices (N, 4, 4, armature space) of the upper arm and forearm putting the
    hand's head at ``wrist`` (N, 3, armature space), and how many could not reach."""
    up, fore, hand = bmap.bone("upper_arm", side), bmap.bone("forearm", side), bmap.bone("hand", side)
    ru, rf, rh = _rest(arm, up), _rest(arm, fore), _rest(arm, hand)
    s, e0, w0 = ru[:3, 3], rf[:3, 3], rh[:3, 3]
    sign = 1.0 if side == "R" else -1.0
    out_world = g[:3, :3] @ (np.array(pianist.ELBOW_OUT) * [sign, 1.0, 1.0])
    pole = np.linalg.inv(np.array(arm.matrix_world))[:3, :3] @ out_world
    elbow, short = _two_bone(s, e0, w0, wrist, pole / np.linalg.norm(pole))
    n = len(wrist)
    r1 = _swing(np.tile((e0 - s) / np.linalg.norm(e0 - s), (n, 1)), _unit_rows(elbow - s))
    pu = np.tile(np.eye(4), (n, 1, 1))
    pu[:, :3, :3] = r1 @ ru[:3, :3]
    pu[:, :3, 3] = s
    f1 = r1 @ ((w0 - e0) / np.linalg.norm(w0 - e0))
    r2 = _swing(f1, _unit_rows(wrist - elbow))
    pf = np.tile(np.eye(4), (n, 1, 1))
    pf[:, :3, :3] = r2 @ r1 @ rf[:3, :3]
    pf[:, :3, 3] = elbow
    return {up: pu, fore: pf}, int(short.sum())


def _unit_rows(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def target_poses(arm, bmap, side, ours, geo, g):
    """({bone: (N, 4, 4)} the armature-space pose matrices of the character's hand, chain
    bones, hand control (and arm) from our bones' world matrices ``ours`` (N, 16, 4, 4);
    the bones to key; the samples a plain arm could not reach)."""
    inv_w = np.linalg.inv(np.array(arm.matrix_world))
    d = _offsets(arm, bmap, side, geo)
    hand = bmap.bone("hand", side)
    names = [hand] + [bmap.bone(r, side) for r in bm.CHAIN_ROLES]
    poses = {name: inv_w @ ours[:, i] @ d[name] for i, name in enumerate(names)}
    ctrl = bmap.control(side)
    keyed = [ctrl] + names[1:]
    out_of_reach = 0
    if ctrl != hand:
        poses[ctrl] = poses[hand] @ (np.linalg.inv(_rest(arm, hand)) @ _rest(arm, ctrl))
    elif bmap.has_arm(side) and _descends_bone(arm, hand, bmap.bone("forearm", side)):
        arm_poses, out_of_reach = _arm_poses(arm, bmap, side, poses[hand][:, :3, 3], g)
        poses.update(arm_poses)
        keyed += list(arm_poses)
    return poses, keyed, out_of_reach


def _descends_bone(arm, name, ancestor):
    b = arm.data.bones[name].parent
    while b is not None:
        if b.name == ancestor:
            return True
        b = b.parent
    return False


def local_poses(arm, poses, keyed):
    """{bone: (N, 4, 4)} the pose-bone matrices (``matrix_basis``) of the ``keyed`` bones
    that give ``poses``: relative to the nearest ancestor with a pose (bones between stay
    at rest), or to the rest pose."""
    out = {}
    for name in keyed:
        a = arm.data.bones[name].parent
        while a is not None and a.name not in poses:
            a = a.parent
        rest = _rest(arm, name)
        if a is None:
            out[name] = np.linalg.inv(rest) @ poses[name]
        else:
            ra = _rest(arm, a.name)
            out[name] = np.linalg.inv(rest) @ ra @ np.linalg.inv(poses[a.name]) @ poses[name]
    return out


# --- the character's joint limits ---------------------------------------------------------------------
EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


def joint_limits(pb) -> list:
    """[(Euler order, ((use, min, max) for x, y, z))] of the pose bone: its Limit Rotation
    constraints in local space, then its IK limits."""
    out = []
    for c in pb.constraints:
        if c.type != "LIMIT_ROTATION" or c.mute or c.influence <= 0 or c.owner_space != "LOCAL":
            continue
        order = getattr(c, "euler_order", "AUTO")
        if order not in EULER_ORDERS:  # AUTO: the bone's own order
            order = pb.rotation_mode if pb.rotation_mode in EULER_ORDERS else "XYZ"
        out.append(
            (
                order,
                tuple((getattr(c, f"use_limit_{a}"), getattr(c, f"min_{a}"), getattr(c, f"max_{a}")) for a in "xyz"),
            )
        )
    ik = tuple(
        (getattr(pb, f"use_ik_limit_{a}"), getattr(pb, f"ik_min_{a}"), getattr(pb, f"ik_max_{a}")) for a in "xyz"
    )
    if any(use for use, _, _ in ik):
        out.append(("XYZ", ik))
    return out


def clamp_to_limits(arm, basis):
    """Each keyed bone's rotations (``basis``: bone -> (N, 4, 4), changed in place) clamped
    into its ``joint_limits``; (bone samples clamped, the largest turn in degrees)."""
    count, worst = 0, 0.0
    for name, m in basis.items():
        limits = joint_limits(arm.pose.bones[name])
        if not limits:
            continue
        r = m[:, :3, :3].copy()
        for order, axes in limits:
            for i in range(len(r)):
                e = tuple(Matrix(r[i].tolist()).to_euler(order))
                v = [min(max(x, lo), hi) if use else x for x, (use, lo, hi) in zip(e, axes)]
                if any(abs(a - b) > 1e-9 for a, b in zip(v, e)):
                    r[i] = np.array(Euler(v, order).to_matrix())
        cos = (np.einsum("nji,nji->n", m[:, :3, :3], r) - 1) / 2
        turn = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        moved = turn > 1e-4
        if moved.any():
            count += int(moved.sum())
            worst = max(worst, float(turn.max()))
            m[:, :3, :3] = r
    return count, worst


# --- keys ---------------------------------------------------------------------------------------------
def _quaternions(r):
    """(N, 3, 3) -> (N, 4) w x y z, each on the side of the one before (no flips)."""
    q = np.array([Matrix(m.tolist()).to_quaternion() for m in r])
    flip = np.r_[False, np.einsum("ni,ni->n", q[1:], q[:-1]) < 0]
    q[np.logical_xor.accumulate(flip)] *= -1
    return q


def _rotation_channels(pb, r):
    """(data path, (N, k) values) of the rotations (N, 3, 3) in the bone's rotation mode."""
    mode = pb.rotation_mode
    if mode == "QUATERNION":
        return "rotation_quaternion", _quaternions(r)
    if mode == "AXIS_ANGLE":
        q = _quaternions(r)
        ang = 2 * np.arccos(np.clip(q[:, 0], -1, 1))
        axis = q[:, 1:] / np.maximum(np.sin(ang / 2), 1e-12)[:, None]
        axis[ang < 1e-9] = (0.0, 1.0, 0.0)
        return "rotation_axis_angle", np.column_stack([ang, axis])
    eulers, prev = [], None
    for m in r:
        e = Matrix(m.tolist()).to_euler(mode, prev) if prev is not None else Matrix(m.tolist()).to_euler(mode)
        eulers.append(tuple(e))
        prev = e
    return "rotation_euler", np.array(eulers)


class _Channel:
    interpolation = INTERPOLATION_LINEAR


def write_keys(arm, action, basis, frames, with_location) -> int:
    """Keys of the ``basis`` matrices (bone -> (N, 4, 4)) at ``frames``; location only for
    ``with_location``. Returns the number of keys."""
    stats = keyframes.KeyframeStats()
    for name, m in basis.items():
        pb = arm.pose.bones[name]
        path, values = _rotation_channels(pb, m[:, :3, :3])
        keyframes.write_channels(action, arm, pb.path_from_id(path), _Channel, frames, stats, group=name, values=values)
        if name in with_location:
            loc = m[:, :3, 3]
            if not pb.bone.use_local_location:  # the channel is in the parent's axes
                rel = (
                    _rest(arm, name)
                    if pb.parent is None
                    else np.linalg.inv(_rest(arm, pb.parent.name)) @ _rest(arm, name)
                )
                loc = loc @ rel[:3, :3].T
            keyframes.write_channels(
                action, arm, pb.path_from_id("location"), _Channel, frames, stats, group=name, values=loc
            )
    return stats.keys


# --- the user's armature as it was ------------------------------------------------------------------
@dataclass
class _RigState:
    arm: object
    matrix_world: object = None
    had_animation: bool = False
    action: object = None
    pushed: object = None  # the NLA track our push-down made
    switch: dict = field(default_factory=dict)  # (bone, prop) -> value (None: absent)

    @classmethod
    def take(cls, arm, bmap):
        st = cls(arm, arm.matrix_world.copy(), arm.animation_data is not None)
        if arm.animation_data is not None:
            st.action = arm.animation_data.action
        for bone, prop, _ in bmap.switch.values():
            pb = arm.pose.bones[bone]
            st.switch[(bone, prop)] = pb.get(prop)
        return st

    def restore(self):
        arm = self.arm
        arm.matrix_world = self.matrix_world
        if self.pushed is not None:
            arm.animation_data.nla_tracks.remove(self.pushed)
        if not self.had_animation:
            arm.animation_data_clear()
        elif arm.animation_data is not None:
            arm.animation_data.action = self.action
        for (bone, prop), value in self.switch.items():
            pb = arm.pose.bones[bone]
            if value is None:
                if prop in pb:
                    del pb[prop]
            else:
                pb[prop] = value


def _new_action(arm, state):
    """A new action for the character's performance; the action it had (not one of ours)
    pushed down to the NLA, as its Push Down button does."""
    ad = arm.animation_data or arm.animation_data_create()
    old = ad.action
    if old is not None and not old.get("piano_anim"):
        track = ad.nla_tracks.new()
        track.name = old.name
        track.strips.new(old.name, int(old.frame_range[0]), old)
        state.pushed = track
    ad.action = None
    action = keyframes._new_action(arm.name + ACTION_SUFFIX)
    keyframes._assign(arm, action)
    return action, (old if old is not None and old.get("piano_anim") else None)


def _make_way(objs):
    """Our hands hidden (kept: they are what the character's keys were made from); our
    pianist's body and bench removed (the character has its own)."""
    for o in [r.armature for r in objs.hands.values()] + list(objs.meshes.values()):
        o.hide_viewport = o.hide_render = True
        o.hide_set(True)
    bpy.data.batch_remove([o for o in (objs.body, objs.bench) if o is not None])
    objs.body = objs.bench = None


# --- the entry points ---------------------------------------------------------------------------
def _stage(arm, bmap, place, result_box):
    def stage(objs, result, scene):
        import time

        t0 = time.perf_counter()
        state = _RigState.take(arm, bmap)
        try:
            size = result.pipeline.hand_size
            g = placement(arm, bmap, size.scale)
            _place(objs, arm, g, place, scene)
            bpy.context.view_layer.update()
            frames = sample_times(result)
            hidden = [o for o in [arm, *arm.children_recursive] if not o.hide_viewport]
            for o in hidden:
                o.hide_viewport = True
            try:
                ours = sample_hands(objs, frames, scene)
            finally:
                for o in hidden:
                    o.hide_viewport = False
            t1 = time.perf_counter()
            action, previous = _new_action(arm, state)
            keys = miss = clamped = 0
            clamped_deg = 0.0
            for side in bm.SIDES:
                poses, keyed, short = target_poses(arm, bmap, side, ours[side], objs.hands[side].geometry, g)
                miss += short
                basis = local_poses(arm, poses, keyed)
                n, deg = clamp_to_limits(arm, basis)
                clamped, clamped_deg = clamped + n, max(clamped_deg, deg)
                keys += write_keys(arm, action, basis, frames, {bmap.control(side)})
                if side in bmap.switch:
                    bone, prop, value = bmap.switch[side]
                    arm.pose.bones[bone][prop] = value
            if previous is not None:
                bpy.data.actions.remove(previous)
            _make_way(objs)
            result_box.update(
                placement=g,
                samples=len(frames),
                keys=keys,
                out_of_reach=miss,
                clamped=clamped,
                clamped_deg=clamped_deg,
                timings={"sampling": t1 - t0, "retarget": time.perf_counter() - t1},
            )
        except BaseException:
            state.restore()
            raise

    return stage


def play_on_rig(context, filepath, rig, *, bone_map=None, place="piano", **load_options) -> CharacterResult:
    """Animate the MIDI file ``filepath`` on the character ``rig`` (an armature object, its
    name, or ``FILE.blend:NAME``). ``bone_map``: a preset name of ``bone_map.PRESETS``, a
    ``bone_map.BoneMap``, (role.side, bone) pairs, or None (the armature's own map from the
    panel if it has one, else detected). ``place``: "piano" (moved before the character)
    or "character" (moved to the piano). Other options as ``performance.load``'s (the hand
    size is the character's). Bad input raises one of performance.USER_ERRORS and leaves
    the file as it was."""
    if place not in PLACES:
        raise CharacterError(f"place must be one of {', '.join(PLACES)}, not {place!r}")
    if "hand_size" in load_options:
        raise CharacterError("the hand size is the character's own (measured from its bones)")
    scene = load_options.get("scene") or context.scene
    snapshot = performance._snapshot()
    try:
        arm = resolve_rig(rig, scene)
        bmap = resolve_bone_map(arm, bone_map)
        measured = measure_hand(arm, bmap)
        size = hand_size_of(measured)
        box = {}
        result = performance.load(
            context, filepath, hand_size=size, after=_stage(arm, bmap, place, box), **load_options
        )
    except BaseException:
        created = performance._created_since(snapshot)
        if created:
            bpy.data.batch_remove(created)
        raise
    return CharacterResult(arm, result, bmap, measured, place=place, **box)


def characters(scene) -> list:
    """The armatures of ``scene`` a performance plays on (their action is one of ours, the
    armature is not): what the exporters export in place of our hands."""
    return [
        o
        for o in scene.objects
        if o.type == "ARMATURE"
        and not o.get("piano_anim")
        and o.animation_data is not None
        and o.animation_data.action is not None
        and o.animation_data.action.get("piano_anim")
    ]


def apply_to_rig(context, filepath, rig, **options):
    """``play_on_rig``'s armature object (the character, keyed): for the exporters."""
    return play_on_rig(context, filepath, rig, **options).armature


def resolve_bone_map(arm, bone_map=None) -> bm.BoneMap:
    names = [b.name for b in arm.data.bones]
    if isinstance(bone_map, bm.BoneMap):
        return bone_map
    if isinstance(bone_map, str) and bone_map:
        if bone_map.upper() not in bm.PRESETS:
            raise bm.BoneMapError(f"no bone map preset {bone_map!r}: one of {', '.join(bm.PRESETS)}")
        return bm.from_preset(bone_map.upper(), names, arm.name)
    if bone_map:
        return bm.from_pairs(bone_map, names, arm.name)
    rows = [(r.role, r.bone) for r in getattr(arm, "piano_bone_map", ())]
    if any(bone for _, bone in rows):
        return bm.from_pairs(rows, names, arm.name)
    return bm.detect(names, arm.name)
