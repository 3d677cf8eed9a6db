"""Export of the performance (blender.export) through Blender's glTF and FBX exporters, and
back: the file imported into an empty scene plays the original's fingertips and keys."""

import numpy as np
import pytest
from midi_builder import notes, track, write

pytestmark = pytest.mark.blender

TIPS = [f"{f}.03.{s}" for s in "RL" for f in ("thumb", "f_index", "f_middle", "f_ring", "f_pinky")]
PITCHES = range(21, 109)
TICKS_PER_FRAME = 32  # 120 bpm, 480 ticks a beat: 960 ticks a second, 30 fps
TIP_TOLERANCE = 0.001  # m
KEY_TOLERANCE = 0.01  # degrees (a white key's front moves 0.03 mm by it)


def quarter_frame_piece(path):
    """Two hands, onsets on quarter frames at 30 fps (not on frames), fast and slow."""
    q = TICKS_PER_FRAME // 4
    right = [(60, 0, 29 * q), (64, 29 * q, 61 * q), (67, 61 * q, 90 * q), (72, 90 * q, 95 * q)]
    right += [(71, 95 * q, 101 * q), (69, 101 * q, 107 * q), (67, 107 * q, 150 * q)]
    left = [(48, 2 * q, 58 * q), (55, 58 * q, 105 * q), (52, 105 * q, 150 * q)]
    return write(path, [track(notes(right), name="Right"), track(notes(left), name="Left")])


def _tips(bpy, arms, lengths):
    """(10, 3) world pads: the tail of each last finger bone, its length the original's (an
    imported bone's length is the importer's guess; its axes are kept, bone_heuristic BLENDER)."""
    from mathutils import Vector

    out = []
    for name in TIPS:
        arm = arms[name[-1]]
        out.append(tuple(arm.matrix_world @ arm.pose.bones[name].matrix @ Vector((0, lengths[name], 0))))
    return np.array(out)


def _sample(bpy, frames, arms, key, lengths):
    """Pads and each key's world rotation at ``frames`` (sub-frames too)."""
    scene = bpy.context.scene
    out = []
    for f in frames:
        whole = int(np.floor(f))
        scene.frame_set(whole, subframe=float(f - whole))
        rot = np.array([np.array(key(p).matrix_world.to_3x3()) for p in PITCHES])
        out.append((_tips(bpy, arms, lengths), rot))
    return out


def _errors(a, b):
    """Max pad distance (m) and max key rotation difference (degrees) of two samplings (the
    angle from atan2(sin, cos) of the relative rotation: exact for small angles in float32)."""
    tips = max(np.linalg.norm(x[0] - y[0], axis=1).max() for x, y in zip(a, b))
    ra = np.array([x[1] for x in a]).reshape(-1, 3, 3)
    rb = np.array([y[1] for y in b]).reshape(-1, 3, 3)
    rel = np.einsum("kji,kjl->kil", ra, rb)
    skew = rel - np.transpose(rel, (0, 2, 1))
    sin = np.linalg.norm(np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1), axis=1) / 2
    cos = (np.trace(rel, axis1=1, axis2=2) - 1) / 2
    return tips, float(np.degrees(np.arctan2(sin, cos)).max())


@pytest.fixture(scope="module")
def original(addon, tmp_path_factory):
    """A performance exported to .glb (once and four times a frame) and .fbx, with the
    original's pads and keys at every frame, quarter frame and onset."""
    import json

    from piano_anim.blender import export, performance

    bpy = addon
    tmp = tmp_path_factory.mktemp("export")
    bpy.ops.wm.read_homefile(use_empty=True)
    result = performance.load(bpy.context, str(quarter_frame_piece(tmp / "quarters.mid")), sound=False)
    objs = result.objects
    arms = {s: objs.hands[s].armature for s in "RL"}
    lengths = {t: arms[t[-1]].pose.bones[t].bone.length for t in TIPS}
    scene = bpy.context.scene
    record = json.loads(bpy.data.texts[performance.TEXT_JSON].as_string())
    onsets = sorted({n["start_frame"] for n in record["notes"]})
    assert any(f % 1 for f in onsets)  # the piece tests sub-frames
    frames = np.arange(scene.frame_start, scene.frame_end + 1, dtype=float)
    quarters = np.arange(scene.frame_start, scene.frame_end + 0.01, 0.25)

    def key(p):
        return objs.piano.keys[p]

    files = {
        "glb": export.export_performance(bpy.context, tmp / "quarters.glb"),
        "glb4": export.export_performance(bpy.context, tmp / "quarters4.glb", samples_per_frame=4),
        "fbx": export.export_performance(bpy.context, tmp / "quarters.fbx"),
    }
    return {
        "files": files,
        "fps": scene.render.fps,
        "frame_start": scene.frame_start,
        "lengths": lengths,
        "onsets": onsets,
        "pitches": sorted({n["pitch"] for n in record["notes"]}),
        "frames": (frames, _sample(bpy, frames, arms, key, lengths)),
        "quarters": (quarters, _sample(bpy, quarters, arms, key, lengths)),
        "at_onsets": (onsets, _sample(bpy, onsets, arms, key, lengths)),
    }


def _import(bpy, original, name):
    """The exported file ``name`` in an empty scene at the original's frame rate: (armatures,
    key, the imported frame of the original's frame 0). The glTF clip starts at the scene's
    first frame (time 0, imported at frame 0); FBX's times are the frames' own."""
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.render.fps = original["fps"]
    path = original["files"][name].filepath
    if path.endswith(".fbx"):
        bpy.ops.import_scene.fbx(filepath=path, automatic_bone_orientation=False, anim_offset=0.0)
        offset = 0.0
    else:
        bpy.ops.import_scene.gltf(filepath=path, bone_heuristic="BLENDER")
        offset = -original["frame_start"]
    arms = {}
    for obj in bpy.data.objects:
        for side in "RL":
            if obj.type == "ARMATURE" and f"f_index.03.{side}" in obj.pose.bones:
                arms[side] = obj
    return arms, lambda p: bpy.data.objects[f"Key.{p:03d}"], offset


def _check(bpy, original, imported, which):
    arms, key, offset = imported
    times, expected = original[which]
    return _errors(expected, _sample(bpy, np.asarray(times) + offset, arms, key, original["lengths"]))


def test_glb_is_one_clip_named_after_the_piece_without_redundant_channels(original):
    from piano_anim.export_files import read_json

    doc = read_json(original["files"]["glb"].filepath)
    assert [a["name"] for a in doc["animations"]] == ["quarters"]
    names = [n.get("name", "") for n in doc["nodes"]]
    assert "Hand.R" in names and "Hand.L" in names and "f_index.03.L" in names
    assert not [n for n in names if n.startswith(("ik.", "pole.")) or ".spread." in n]  # baked into the deform bones
    assert not {"Piano Camera", "Key Light", "Stage.Floor"} & set(names)
    animated = {names[c["target"]["node"]] for c in doc["animations"][0]["channels"]}
    keys = {n for n in animated if n.startswith("Key.")}
    assert keys == {f"Key.{p:03d}" for p in original["pitches"]}  # still keys carry no channel
    assert {"Hand.R.Mesh", "Hand.L.Mesh"} <= {names[i] for i in range(len(names)) if "skin" in doc["nodes"][i]}


def test_glb_round_trip_matches_the_scene(original, addon):
    bpy = addon
    imported = _import(bpy, original, "glb")
    assert len(bpy.data.actions) == 1  # one clip: one action (a slot per object)
    tips, angle = _check(bpy, original, imported, "frames")
    print(f"glb, every frame: pads {tips * 1000:.4f} mm, keys {angle:.5f} deg")
    assert tips < TIP_TOLERANCE and angle < KEY_TOLERANCE


def test_glb_sampled_four_times_a_frame_matches_between_frames(original, addon):
    bpy = addon
    imported = _import(bpy, original, "glb4")
    tips, angle = _check(bpy, original, imported, "at_onsets")
    print(f"glb x4, at the onsets: pads {tips * 1000:.4f} mm, keys {angle:.5f} deg")
    assert tips < TIP_TOLERANCE and angle < KEY_TOLERANCE
    tips, angle = _check(bpy, original, imported, "quarters")
    assert tips < TIP_TOLERANCE and angle < KEY_TOLERANCE


def test_glb_once_a_frame_between_frames_is_interpolated(original, addon):
    """Once a frame, an onset between frames is where a game engine interpolates: the pads
    are off there (so the x4 test above measures something), exact on the frames."""
    bpy = addon
    imported = _import(bpy, original, "glb")
    tips, angle = _check(bpy, original, imported, "at_onsets")
    print(f"glb x1, at the onsets: pads {tips * 1000:.3f} mm, keys {angle:.4f} deg")
    assert tips > TIP_TOLERANCE or angle > KEY_TOLERANCE


def test_fbx_round_trip_has_the_armatures_and_an_action_and_matches(original, addon):
    bpy = addon
    imported = _import(bpy, original, "fbx")
    arms = imported[0]
    assert set(arms) == {"R", "L"}
    assert all(a.animation_data is not None and a.animation_data.action is not None for a in arms.values())
    tips, angle = _check(bpy, original, imported, "frames")
    print(f"fbx, every frame: pads {tips * 1000:.4f} mm, keys {angle:.5f} deg")
    assert tips < TIP_TOLERANCE and angle < KEY_TOLERANCE
