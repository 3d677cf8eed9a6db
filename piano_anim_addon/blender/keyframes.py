"""PerformanceMotion -> F-curves on the scene of ``blender.scene``, in bulk.

Every ``motion.model.Curve`` becomes F-curves whose points sit at
``frame = start_frame + time * fps`` (sub-frame keys: exact at any frame rate), written
with the bulk API (``keyframe_points.add(n)`` + ``foreach_set("co" / "interpolation")`` +
``fc.update()``), never with ``keyframe_insert`` loops.

Channels (``s`` is ``R`` or ``L``; see ``blender.scene`` and ``blender.hand_rig``):
    ``Hand.s``: ``pose.bones["hand.s"].location`` / ``.rotation_euler`` (wrist),
        ``pose.bones["ik.<finger>.s"].location`` (IK targets; the keyboard-frame target
        converted to the bone's rest axes), ``pose.bones["<tip>.03.s"].constraints["IK"]
        .influence`` and ``pose.bones["<bone>.s"].rotation_euler`` (FK angles; an MCP's z, and
        the thumb's CMC y and z, on its ``<finger>.spread.s`` bone).
    ``Key.021`` .. ``Key.108``: ``rotation_euler[0]`` (radians), one slot each in the
        shared action ``Piano Performance Keys`` (before Blender 4.4, which has no action
        slots: one action per key).
    ``Pedal.<name>``: ``rotation_euler[0]`` = curve value (0..1) x ``obj["press_angle"]``.

Actions are created new (named ``Piano Performance <object>``, custom property
``piano_anim``); ``clear_animation`` removes what an earlier run wrote.
"""

import time
from dataclasses import dataclass

import bpy
import numpy as np
from bpy_extras import anim_utils

from . import hand_rig

ACTION_PREFIX = "Piano Performance"
KEYS_ACTION = f"{ACTION_PREFIX} Keys"
PEDALS_ACTION = f"{ACTION_PREFIX} Pedals"


@dataclass
class KeyframeStats:
    fcurves: int = 0
    keys: int = 0
    seconds: float = 0.0
    first_frame: float | None = None
    last_frame: float | None = None

    def add(self, fc_count, key_count, frames):
        self.fcurves += fc_count
        self.keys += key_count
        if len(frames):
            lo, hi = float(frames[0]), float(frames[-1])
            self.first_frame = lo if self.first_frame is None else min(self.first_frame, lo)
            self.last_frame = hi if self.last_frame is None else max(self.last_frame, hi)


def scene_fps(scene) -> float:
    return scene.render.fps / scene.render.fps_base


def _new_action(name):
    action = bpy.data.actions.new(name)
    action["piano_anim"] = True
    return action


def _assign(obj, action, slot_name=None):
    """Assign ``action`` (new in this run) to ``obj``, with a new slot ``slot_name`` of
    its own when the action is shared."""
    ad = obj.animation_data or obj.animation_data_create()
    ad.action = action
    if slot_name is not None and hasattr(action, "slots"):
        ad.action_slot = action.slots.new(id_type="OBJECT", name=slot_name)
    return ad


def _fcurve(action, obj, data_path, index, group):
    if not hasattr(action, "fcurve_ensure_for_datablock"):  # Blender 4.2 / 4.3
        fc = action.fcurves.find(data_path, index=index)
        return fc or action.fcurves.new(data_path, index=index, action_group=group)
    if "group_name" in bpy.types.Action.bl_rna.functions["fcurve_ensure_for_datablock"].parameters:  # 5.0+
        return action.fcurve_ensure_for_datablock(obj, data_path, index=index, group_name=group)
    fc = action.fcurve_ensure_for_datablock(obj, data_path, index=index)  # Blender 4.4 / 4.5: no group_name
    if group and fc.group is None:
        bag = anim_utils.action_get_channelbag_for_slot(action, obj.animation_data.action_slot)
        fc.group = bag.groups.get(group) or bag.groups.new(group)
    return fc


def _write(fc, frames, values, interpolation):
    n = len(frames)
    kp = fc.keyframe_points
    if len(kp):
        kp.clear()
    kp.add(n)
    co = np.empty((n, 2), dtype=np.float32)
    co[:, 0] = frames
    co[:, 1] = values
    kp.foreach_set("co", co.ravel())
    kp.foreach_set("interpolation", np.full(n, int(interpolation), dtype=np.int32))
    fc.update()


def write_channels(action, obj, data_path, curve, frames, stats, group="", values=None, indices=None):
    """One F-curve per column of ``values`` (default: the curve's values)."""
    vals = np.asarray(curve.values if values is None else values, dtype=np.float64)
    if vals.ndim == 1:
        vals = vals[:, None]
        indices = indices or (0,)
    indices = indices or tuple(range(vals.shape[1]))
    for col, index in enumerate(indices):
        fc = _fcurve(action, obj, data_path, index, group)
        _write(fc, frames, vals[:, col], curve.interpolation)
    stats.add(len(indices), len(indices) * len(frames), frames)


def _frames(curve, start_frame, fps):
    return start_frame + np.asarray(curve.times, dtype=np.float64) * fps


def _bone(arm_obj, name):
    if name not in arm_obj.pose.bones:
        raise KeyError(f"the armature {arm_obj.name!r} has no bone {name!r}")
    return arm_obj.pose.bones[name]


def write_hand(rig, hand, start_frame, fps, stats):
    """The motion of one hand (motion.model.HandMotion) onto its rig (hand_rig.HandRig)."""
    side, arm_obj = rig.side, rig.armature
    action = _new_action(f"{ACTION_PREFIX} {arm_obj.name}")
    _assign(arm_obj, action)
    wrist = _bone(arm_obj, rig.wrist)
    wrist_path = wrist.path_from_id()
    loc = hand_rig.head_locations(arm_obj, rig.wrist, np.asarray(hand.wrist_location.values).reshape(-1, 3))
    write_channels(
        action,
        arm_obj,
        f"{wrist_path}.location",
        hand.wrist_location,
        _frames(hand.wrist_location, start_frame, fps),
        stats,
        rig.wrist,
        values=loc,
    )
    write_channels(
        action,
        arm_obj,
        f"{wrist_path}.rotation_euler",
        hand.wrist_rotation,
        _frames(hand.wrist_rotation, start_frame, fps),
        stats,
        rig.wrist,
    )
    for finger, curve in sorted(hand.fingertip_targets.items()):
        name = rig.ik_target(finger)
        pb = _bone(arm_obj, name)
        loc = hand_rig.head_locations(arm_obj, name, np.asarray(curve.values).reshape(-1, 3))
        write_channels(
            action,
            arm_obj,
            f"{pb.path_from_id()}.location",
            curve,
            _frames(curve, start_frame, fps),
            stats,
            name,
            values=loc,
        )
    for finger, curve in sorted(hand.ik_influence.items()):
        tip = rig.tip_bone(finger)
        pb = _bone(arm_obj, tip)
        con = pb.constraints.get(hand_rig.IK_NAME)
        if con is None:
            raise KeyError(f"bone {tip!r} of {arm_obj.name!r} has no {hand_rig.IK_NAME!r} constraint")
        write_channels(
            action, arm_obj, con.path_from_id("influence"), curve, _frames(curve, start_frame, fps), stats, tip
        )
    # a joint's Euler angles go on the bones that turn it (an MCP's z on its spread bone)
    turned_by = {name: bones for f in range(1, 6) for name, bones in zip(rig.chain(f), rig.joint_bones(f))}
    for bone, curve in sorted(hand.fk_angles.items()):
        name = bone if bone.endswith(f".{side}") else f"{bone}.{side}"
        frames = _frames(curve, start_frame, fps)
        vals = np.asarray(curve.values, dtype=np.float64).reshape(len(frames), 3)
        for target, channels, _ in turned_by.get(name, [(name, (0, 1, 2), None)]):
            pb = _bone(arm_obj, target)
            write_channels(
                action,
                arm_obj,
                f"{pb.path_from_id()}.rotation_euler",
                curve,
                frames,
                stats,
                target,
                values=vals[:, channels],
                indices=channels,
            )
    return action


def _layered():
    """Blender 4.4+: actions have slots, so one action can animate many objects."""
    return hasattr(bpy.types.Action, "bl_rna") and "slots" in bpy.types.Action.bl_rna.properties


def shared_action(name, obj, shared):
    """The shared action (one slot per object) or, before 4.4, one action per object."""
    if _layered():
        if shared[0] is None:
            shared[0] = _new_action(name)
        _assign(obj, shared[0], obj.name)
        return shared[0]
    action = _new_action(f"{name} {obj.name}")
    _assign(obj, action)
    return action


def write_keys(key_objects, curves, start_frame, fps, stats):
    """Key pitch -> Curve of rotation angles; every key of ``key_objects`` gets a slot in
    one shared action (keys without a curve are reset to rest and left unkeyed)."""
    shared = [None]
    for pitch, obj in key_objects.items():
        obj.rotation_euler[0] = 0.0
        curve = curves.get(pitch)
        if curve is None:
            continue
        action = shared_action(KEYS_ACTION, obj, shared)
        write_channels(
            action, obj, "rotation_euler", curve, _frames(curve, start_frame, fps), stats, "Key", indices=(0,)
        )
    return shared[0]


def write_pedals(pedal_objects, curves, start_frame, fps, stats):
    shared = [None]
    for name, curve in curves.items():
        obj = pedal_objects.get(name)
        if obj is None:
            raise KeyError(f"no pedal object for {name!r} (have {sorted(pedal_objects)})")
        action = shared_action(PEDALS_ACTION, obj, shared)
        vals = np.asarray(curve.values, dtype=np.float64) * float(obj.get("press_angle", 1.0))
        write_channels(
            action,
            obj,
            "rotation_euler",
            curve,
            _frames(curve, start_frame, fps),
            stats,
            "Pedal",
            values=vals,
            indices=(0,),
        )
    return shared[0]


def animated_objects(objs):
    return (
        [rig.armature for rig in objs.hands.values()]
        + list(objs.piano.keys.values())
        + list(objs.piano.pedals.values())
    )


def clear_animation(objs):
    """Unassign and remove the actions an earlier run wrote on the scene's objects."""
    actions = set()
    for obj in animated_objects(objs):
        ad = obj.animation_data
        if ad is not None and ad.action is not None and ad.action.get("piano_anim"):
            actions.add(ad.action)
            ad.action = None
    for action in actions:
        if action.users == 0:
            bpy.data.actions.remove(action)


def write_motion(motion, objs, start_frame=1, fps=None, scene=None) -> KeyframeStats:
    """Write ``motion`` (motion.model.PerformanceMotion) onto the scene objects ``objs``
    (blender.scene.SceneObjects). ``fps`` defaults to the scene's frame rate."""
    t0 = time.perf_counter()
    scene = scene or bpy.context.scene
    fps = float(fps or scene_fps(scene))
    stats = KeyframeStats()
    clear_animation(objs)
    for side, hand in motion.hands.items():
        rig = objs.hands.get(side)
        if rig is None:
            raise KeyError(f"the scene has no armature for hand {side!r}")
        write_hand(rig, hand, start_frame, fps, stats)
    write_keys(objs.piano.keys, motion.keys, start_frame, fps, stats)
    write_pedals(objs.piano.pedals, motion.pedals, start_frame, fps, stats)
    stats.seconds = time.perf_counter() - t0
    return stats
