"""Your own character plays (blender.character): the performance on a Rigify-generated rig
(Rigify ships with Blender), its metarig and a plain Mixamo-named skeleton built here with
rolls of its own, each checked in the evaluated scene: the character's own fingertips (the
tails of its tip bones: Rigify's DEF- bones) on the planned keys at every onset
(scripts/evaluate_performance.py's key tables and tolerances), the same as our hands'
pads, and no constraint added. Bad input: an armature without hand bones is told which
bones are missing, and the file is left as it was."""

import json
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.blender

PIECE = "beringer/midi/scales_c_major.mid"  # two octaves up and down, both hands: thumb under, finger over


@pytest.fixture(scope="module")
def rigify_blend(tmp_path_factory):
    """A .blend with Rigify's human metarig and the rig generated from it (about 6 s)."""
    bpy = pytest.importorskip("bpy")
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.preferences.addon_enable(module="rigify")
    bpy.ops.object.armature_human_metarig_add()
    bpy.ops.pose.rigify_generate()
    path = tmp_path_factory.mktemp("rigify") / "character.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def _open(path):
    import bpy

    bpy.ops.wm.open_mainfile(filepath=str(path))
    return bpy


def _constraints(arm):
    return sum(len(pb.constraints) for pb in arm.pose.bones)


def _pads_match(char, frames):
    """Largest distance (m) between the character's tips and our hands' pads at ``frames``."""
    import bpy

    from piano_anim.assets.hand_geometry import RIG_NAMES

    objs, arm, scene = char.load.objects, char.armature, bpy.context.scene
    for r in objs.hands.values():
        r.armature.hide_viewport = False
    worst = 0.0
    for f in frames:
        scene.frame_set(int(f), subframe=float(f - int(f)))
        dg = bpy.context.evaluated_depsgraph_get()
        ea = arm.evaluated_get(dg)
        for s, rig in objs.hands.items():
            ours = rig.fingertips_world(dg)
            theirs = np.array([ea.matrix_world @ ea.pose.bones[char.bone_map.tip(f_, s)].tail for f_ in RIG_NAMES])
            worst = max(worst, float(np.linalg.norm(ours - theirs, axis=1).max()))
    for r in objs.hands.values():
        r.armature.hide_viewport = True
    return worst


def _on_keys(ev, char, record, label):
    """The onset check on the character's pads: at least 99% of the notes on their keys."""
    rep = ev.evaluate_character(char, record)
    print(
        f"{label}: {rep.correct}/{rep.notes} at the onsets, worst off key {rep.max_offkey_mm:.2f} mm, "
        f"height {rep.max_height_mm:.2f} mm; mid-note, key down: {rep.causes or 'all on their keys'}; "
        f"{char.clamped} samples clamped into joint limits"
    )
    assert rep.share >= 0.99, rep.failed_notes


def _play(bpy, shared_data, rig, **options):
    from piano_anim.blender import character

    char = character.play_on_rig(bpy.context, str(shared_data / PIECE), rig, sound=False, **options)
    record = json.loads(bpy.data.texts["piano_performance.json"].as_string())
    return char, record


def test_rigify_generated_rig_plays_with_its_deform_fingertips_on_the_keys(rigify_blend, shared_data, ev):
    bpy = _open(rigify_blend)
    arm = bpy.data.objects["rig"]
    before = _constraints(arm)
    char, record = _play(bpy, shared_data, "rig")
    assert char.bone_map.name == "RIGIFY"
    _on_keys(ev, char, record, "Rigify")
    assert char.bone_map.tip("f_index", "R") == "DEF-f_index.03.R"
    # the controls are keyed (FK finger controls, the hand's IK control), the switch at IK
    paths = {fc.data_path for fc in _fcurves(arm)}
    assert 'pose.bones["f_index.01.R"].rotation_quaternion' in paths
    assert 'pose.bones["hand_ik.L"].location' in paths
    assert not any("DEF-" in p or "ORG-" in p for p in paths)
    assert arm.pose.bones["upper_arm_parent.R"]["IK_FK"] == 0.0
    # baked: plain keys, no constraint added, the pads where our hands' are
    assert _constraints(arm) == before
    frames = np.round(np.linspace(record["frame_start"], record["frame_end"], 25))  # on its keys
    assert _pads_match(char, frames) < 0.001


def _fcurves(arm):
    action = arm.animation_data.action
    if hasattr(action, "layers") and action.layers:
        return [fc for bag in action.layers[0].strips[0].channelbags for fc in bag.fcurves]
    return list(action.fcurves)


def test_rigify_metarig_plays(rigify_blend, shared_data, ev):
    bpy = _open(rigify_blend)
    bpy.data.objects.remove(bpy.data.objects["rig"])
    char, record = _play(bpy, shared_data, "metarig", place="character")
    assert char.bone_map.name == "METARIG"
    _on_keys(ev, char, record, "metarig")
    assert char.out_of_reach == 0


# --- a plain skeleton with Mixamo's names -----------------------------------------------------
MIXAMO_FINGERS = ("Thumb", "Index", "Middle", "Ring", "Pinky")
# hand frame (x towards the little finger, y along the fingers, z the back), metres: the
# base of each finger, its direction and its three segment lengths
HAND = {
    "Thumb": ((-0.020, 0.015, -0.016), (-0.40, 0.82, -0.40), (0.044, 0.034, 0.026)),
    "Index": ((-0.021, 0.084, 0.0), (-0.08, 1.0, 0.0), (0.047, 0.026, 0.019)),
    "Middle": ((0.0, 0.087, 0.003), (0.0, 1.0, 0.0), (0.050, 0.030, 0.020)),
    "Ring": ((0.019, 0.082, 0.0), (0.06, 1.0, 0.0), (0.046, 0.029, 0.019)),
    "Pinky": ((0.034, 0.073, -0.006), (0.14, 1.0, 0.0), (0.037, 0.021, 0.016)),
}


MIXAMO = {
    "prefix": "mixamorig:",
    "side": lambda s: "Right" if s == "R" else "Left",
    "name": lambda part, s: f"{s}{part}",
    "spine": ("Hips", "Spine", "Spine2"),
    "shoulder": "Shoulder",
    "upper_arm": ("Arm",),
    "forearm": ("ForeArm",),
    "hand": "Hand",
    "metacarpal": None,
    "finger": lambda f, k: f"Hand{f}{k}",
}
MPFB = {  # with the default rig's twist bones and the metacarpals between
    "prefix": "",
    "side": lambda s: s,
    "name": lambda part, s: f"{part}.{s}",
    "spine": ("root", "spine03", "spine01"),
    "shoulder": "clavicle",
    "upper_arm": ("upperarm01", "upperarm02"),
    "forearm": ("lowerarm01", "lowerarm02"),
    "hand": "wrist",
    "metacarpal": lambda i: f"metacarpal{i}",
    "finger": lambda f, k: f"finger{MIXAMO_FINGERS.index(f) + 1}-{k}",
}


def build_skeleton(bpy, naming, name, scale=1.0, turn=0.0):
    """A humanoid in T-pose (facing -y, then turned by ``turn`` radians about z) with
    ``naming``'s bone names (MIXAMO, MPFB), in units of ``scale`` metres under an object
    scaled by ``scale`` (Mixamo's FBX files come in centimetres under 0.01), every bone with
    a roll of its own."""
    from mathutils import Vector

    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    obj.scale = (scale,) * 3
    obj.location = (1.5, 0.7, 0.0)
    obj.rotation_euler = (0.0, 0.0, turn)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    eb = data.edit_bones
    k = 1.0 / scale
    rolls = iter(np.radians(np.arange(0, 9000, 37) % 360 - 180))
    pre = naming["prefix"]

    def bone(n, head, tail, parent=None, connect=False):
        b = eb.new(pre + n)
        b.head, b.tail = Vector(head) * k, Vector(tail) * k
        b.roll = float(next(rolls))
        if parent:
            b.parent = eb[pre + parent]
            b.use_connect = connect
        return n

    def chain(names, start, end, parent):
        """Bones splitting start-end into len(names) connected segments."""
        pts = np.linspace(start, end, len(names) + 1)
        for i, n in enumerate(names):
            parent = bone(n, pts[i], pts[i + 1], parent, i > 0)
        return parent

    spine = chain(naming["spine"], (0, 0, 1.0), (0, 0, 1.42), None)
    for side, sx in (("R", -1.0), ("L", 1.0)):
        nm = lambda part, side=side: naming["name"](part, naming["side"](side))  # noqa: E731
        parent = bone(nm(naming["shoulder"]), (0.03 * sx, 0, 1.42), (0.17 * sx, 0, 1.45), spine)
        parent = chain([nm(n) for n in naming["upper_arm"]], (0.17 * sx, 0, 1.45), (0.47 * sx, 0, 1.45), parent)
        eb[pre + nm(naming["upper_arm"][0])].use_connect = True
        parent = chain([nm(n) for n in naming["forearm"]], (0.47 * sx, 0, 1.45), (0.73 * sx, 0, 1.45), parent)
        wrist = np.array([0.73 * sx, 0, 1.45])
        hand = bone(nm(naming["hand"]), wrist, wrist + (0.08 * sx, 0, 0), parent, True)
        # the right hand frame in the world: fingers out along the arm (-x), palm down,
        # thumb forward (-y); the left hand its mirror image in x
        frame = np.diag([sx, 1.0, 1.0]) @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float)
        for fi, finger in enumerate(MIXAMO_FINGERS):
            base, d, lengths = HAND[finger]
            p = wrist + frame @ np.asarray(base)
            dw = frame @ (np.asarray(d) / np.linalg.norm(d))
            parent = hand
            if naming["metacarpal"] and fi > 0:
                parent = bone(nm(naming["metacarpal"](fi)), wrist + 0.3 * (p - wrist), p, hand)
            for i, ln in enumerate(lengths):
                parent = bone(nm(naming["finger"](finger, i + 1)), p, p + ln * dw, parent, i > 0)
                p = p + ln * dw
            bone(nm(naming["finger"](finger, 4)), p, p + 0.01 * dw, parent, True)
    bpy.ops.object.mode_set(mode="OBJECT")
    return obj


def build_mixamo(bpy):
    return build_skeleton(bpy, MIXAMO, "Mixamo", scale=0.01)


def test_mixamo_skeleton_plays(bpy_empty, shared_data, ev):
    bpy = bpy_empty
    arm = build_mixamo(bpy)
    char, record = _play(bpy, shared_data, arm)
    assert char.bone_map.name == "MIXAMO"
    _on_keys(ev, char, record, "Mixamo")
    assert char.out_of_reach == 0
    assert char.clamped == 0 and char.limits_warning() == ""  # no joint limits: nothing clamped
    # the measured hand is the one built (index: 47 + 26 + 19 mm)
    assert np.allclose(char.measured.chain_lengths[1], HAND["Index"][2], atol=1e-5)
    assert _constraints(arm) == 0
    paths = {fc.data_path for fc in _fcurves(arm)}
    assert 'pose.bones["mixamorig:RightForeArm"].rotation_quaternion' in paths
    frames = np.round(np.linspace(record["frame_start"], record["frame_end"], 25))  # on its keys
    assert _pads_match(char, frames) < 0.001


def _key_eulers(arm, bone, order):
    """(K, 3) the bone's quaternion keys as Euler angles of ``order``."""
    from mathutils import Quaternion

    path = f'pose.bones["{bone}"].rotation_quaternion'
    curves = sorted((fc for fc in _fcurves(arm) if fc.data_path == path), key=lambda fc: fc.array_index)
    q = np.array([[k.co[1] for k in fc.keyframe_points] for fc in curves]).T
    return np.array([tuple(Quaternion(v).to_euler(order)) for v in q])


def test_the_characters_joint_limits_clamp_its_keys_and_are_reported(bpy_empty, small, ev):
    """A tight Limit Rotation on one finger bone, IK limits on another: their keys stay in
    the limits, the clamps counted; the bones without limits keep their pads on ours."""
    bpy = bpy_empty
    from piano_anim.blender import character

    arm = build_mixamo(bpy)
    limited, ik, free = "mixamorig:RightHandIndex2", "mixamorig:LeftHandMiddle1", "mixamorig:RightHandRing3"
    c = arm.pose.bones[limited].constraints.new("LIMIT_ROTATION")
    c.owner_space = "LOCAL"
    c.euler_order = "YXZ"
    for a in "xyz":
        setattr(c, f"use_limit_{a}", True)
        setattr(c, f"min_{a}", -0.05)
        setattr(c, f"max_{a}", 0.02)
    pb = arm.pose.bones[ik]
    pb.use_ik_limit_x = pb.use_ik_limit_z = True
    pb.ik_min_x, pb.ik_max_x, pb.ik_min_z, pb.ik_max_z = -0.03, 0.03, -0.03, 0.03
    char = character.play_on_rig(bpy.context, str(small), arm, sound=False)
    rep = ev.evaluate_character(char, json.loads(bpy.data.texts["piano_performance.json"].as_string()))
    print(
        f"joint limits: {char.clamped} samples clamped, up to {char.clamped_deg:.1f} deg; "
        f"{rep.correct}/{rep.notes} at the onsets"
    )
    assert char.clamped > 0 and char.clamped_deg > 1.0
    assert "clamped into the character's joint limits" in char.limits_warning()
    e = _key_eulers(arm, limited, "YXZ")  # the angles about x, y, z of the YXZ decomposition
    assert (e >= -0.05 - 1e-4).all() and (e <= 0.02 + 1e-4).all()
    e = _key_eulers(arm, ik, "XYZ")
    assert (np.abs(e[:, [0, 2]]) <= 0.03 + 1e-4).all()
    assert np.abs(_key_eulers(arm, free, "XYZ")).max() > 0.1  # a bone without limits moves freely


def test_mpfb_skeleton_with_twist_bones_and_metacarpals_plays_turned(bpy_empty, shared_data, ev):
    bpy = bpy_empty
    arm = build_skeleton(bpy, MPFB, "Human", turn=np.radians(70))
    char, record = _play(bpy, shared_data, arm)
    assert char.bone_map.name == "MPFB"
    _on_keys(ev, char, record, "MPFB")
    assert char.out_of_reach == 0
    # the twist bones and metacarpals stay at rest: not keyed
    paths = {fc.data_path for fc in _fcurves(arm)}
    assert not any("upperarm02" in p or "lowerarm02" in p or "metacarpal" in p for p in paths)
    frames = np.round(np.linspace(record["frame_start"], record["frame_end"], 25))
    assert _pads_match(char, frames) < 0.001


def test_a_scaled_character_appended_from_a_blend_is_measured_in_the_world(bpy_empty, tmp_path):
    """Mixamo's FBX files come in centimetres under a 0.01 scale: appended, its hands measure
    the hand built (the object's matrix_world evaluated, not the identity it has when read)."""
    bpy = bpy_empty
    from piano_anim.blender import character

    build_mixamo(bpy)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "mixamo.blend"))
    bpy.ops.wm.read_homefile(use_empty=True)
    arm = character.resolve_rig(f"{tmp_path / 'mixamo.blend'}:Mixamo", bpy.context.scene)
    measured = character.measure_hand(arm, character.resolve_bone_map(arm))
    assert np.allclose(measured.chain_lengths[1], HAND["Index"][2], atol=1e-5)


def test_an_armature_without_hands_is_told_what_is_missing_and_the_file_is_kept(bpy_empty, shared_data):
    bpy = bpy_empty
    from piano_anim.blender import bone_map, character

    data = bpy.data.armatures.new("Robot")
    arm = bpy.data.objects.new("Robot", data)
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    b = data.edit_bones.new("claw.R")
    b.tail = (0, 0.1, 0)
    bpy.ops.object.mode_set(mode="OBJECT")
    before = {s: sorted(i.name for i in getattr(bpy.data, s)) for s in ("objects", "actions", "armatures", "texts")}
    with pytest.raises(bone_map.BoneMapError, match="missing hand.R, thumb.01.R"):
        character.play_on_rig(bpy.context, str(shared_data / PIECE), arm, sound=False)
    with pytest.raises(bone_map.BoneMapError, match="mixamorig:RightHand"):
        character.play_on_rig(bpy.context, str(shared_data / PIECE), arm, bone_map="mixamo", sound=False)
    assert {s: sorted(i.name for i in getattr(bpy.data, s)) for s in before} == before
    assert arm.animation_data is None


def test_a_failure_while_keying_the_character_leaves_the_file_as_it_was(bpy_empty, shared_data, monkeypatch):
    bpy = bpy_empty
    from piano_anim.blender import character

    arm = build_mixamo(bpy)
    before = {s: sorted(i.name for i in getattr(bpy.data, s)) for s in ("objects", "actions", "collections", "texts")}
    matrix = [list(r) for r in arm.matrix_world]

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(character, "write_keys", broken)
    with pytest.raises(OSError, match="disk full"):
        character.play_on_rig(bpy.context, str(shared_data / PIECE), arm, place="character", sound=False)
    assert {s: sorted(i.name for i in getattr(bpy.data, s)) for s in before} == before
    assert [list(r) for r in arm.matrix_world] == matrix
    assert arm.animation_data is None


def test_command_line_plays_on_a_character_from_a_blend(rigify_blend, shared_data, tmp_path):
    out = tmp_path / "out.blend"
    glb = tmp_path / "out.glb"
    argv = ["animate", str(shared_data / PIECE), "--rig", f"{rigify_blend}:rig", "-o", str(out), "--no-audio"]
    proc = subprocess.run(
        [sys.executable, "-m", "piano_anim.cli", *argv, "--export", str(glb)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert out.is_file()
    from piano_anim.export_files import read_json

    nodes = {n["name"] for n in read_json(glb)["nodes"]}
    assert "DEF-f_index.03.R" in nodes and "f_index.03.R" not in nodes  # the character's deform bones, not ours
    bad = subprocess.run(
        [sys.executable, "-m", "piano_anim.cli", *argv[:3], f"{rigify_blend}:nobody", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "no object named 'nobody'" in bad.stderr


def _skin(bpy, arm, bone):
    """A triangle the armature deforms with ``bone`` (the character's body)."""
    body = bpy.data.objects.new(arm.name + "Body", bpy.data.meshes.new(arm.name + "Body"))
    body.data.from_pydata([(0, 0, 1.0), (0, 0, 1.4), (0.1, 0, 1.2)], [], [(0, 1, 2)])
    body.vertex_groups.new(name=bone).add([0, 1, 2], 1.0, "REPLACE")
    body.modifiers.new("Armature", "ARMATURE").object = arm
    bpy.context.scene.collection.objects.link(body)
    return body


def test_operator_and_panel_bone_map(addon, small, tmp_path):
    bpy = addon
    bpy.ops.wm.read_homefile(use_empty=True)
    from piano_anim.blender import character
    from piano_anim.export_files import read_json

    arm = build_mixamo(bpy)
    _skin(bpy, arm, "mixamorig:Spine")
    bpy.context.scene.piano_character = arm
    assert bpy.ops.piano.bone_map_fill() == {"FINISHED"}
    rows = {i.role: i.bone for i in arm.piano_bone_map}
    assert rows["f_index.01.R"] == "mixamorig:RightHandIndex1" and rows["hand_control.R"] == ""
    assert character.resolve_bone_map(arm).name == "CUSTOM"  # the edited map is the one used
    assert bpy.ops.piano.animate_character(filepath=str(small), sound=False) == {"FINISHED"}
    assert arm.animation_data.action.name == "Mixamo Piano Performance"
    # the panel's Export exports the character (and its body) in place of our hidden hands
    assert character.characters(bpy.context.scene) == [arm]
    assert bpy.ops.piano.export_performance(filepath=str(tmp_path / "c.glb")) == {"FINISHED"}
    doc = read_json(tmp_path / "c.glb")
    names = [n.get("name", "") for n in doc["nodes"]]
    assert {"Mixamo", "MixamoBody", "mixamorig:RightHandIndex3", "Key.060"} <= set(names)
    assert not {"Hand.R", "Hand.L", "f_index.03.R", "Hand.R.Mesh"} & set(names)
    animated = {names[c["target"]["node"]] for c in doc["animations"][0]["channels"]}
    assert "mixamorig:RightHandIndex1" in animated
    # a map naming a bone the armature lacks: told, and the file kept as it was
    next(i for i in arm.piano_bone_map if i.role == "f_index.02.L").bone = "Index2.L"
    actions = sorted(a.name for a in bpy.data.actions)
    with pytest.raises(RuntimeError, match="no bones named Index2.L"):
        bpy.ops.piano.animate_character(filepath=str(small), sound=False)
    assert sorted(a.name for a in bpy.data.actions) == actions
    assert hasattr(bpy.types, "PIANO_PT_character")
