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


@pytest.mark.smoke
def test_glb_round_trip_matches_the_scene(original, addon):
    bpy = addon
    imported = _import(bpy, original, "glb")
    # one clip: one action with a slot per object (Blender 4.4+), or one action per object of it
    assert all(a.name.startswith("quarters") for a in bpy.data.actions)
    if "slots" in bpy.types.Action.bl_rna.properties:
        assert len(bpy.data.actions) == 1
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
    assert original["files"]["fbx"].clip == "quarters"
    assert all(a.animation_data.action.name.endswith("|quarters") for a in arms.values())  # the take's name
    tips, angle = _check(bpy, original, imported, "frames")
    print(f"fbx, every frame: pads {tips * 1000:.4f} mm, keys {angle:.5f} deg")
    assert tips < TIP_TOLERANCE and angle < KEY_TOLERANCE


def _scene_state(bpy):
    layer = bpy.context.view_layer
    sc = bpy.context.scene
    r = sc.render
    body = bpy.data.objects.get("Pianist.Body")
    return {
        "selected": sorted(o.name for o in layer.objects if o.select_get()),
        "active": layer.objects.active.name if layer.objects.active else None,
        "frames": (sc.frame_current, sc.frame_start, sc.frame_end),
        "time": (r.fps, r.fps_base, r.frame_map_old, r.frame_map_new),
        "scene": sc.name,
        "body": [m.object.name for m in body.modifiers if m.type == "ARMATURE"] if body else None,
        "objects": sorted(o.name for o in bpy.data.objects),
        "actions": sorted(a.name for a in bpy.data.actions),
    }


@pytest.fixture
def performed(addon, small):
    """The small piece animated, with a cube of the user's selected and active."""
    bpy = addon
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.piano.animate_from_midi(filepath=str(small), sound=False)
    cube = bpy.data.objects.new("UserCube", bpy.data.meshes.new("UserMesh"))
    bpy.context.scene.collection.objects.link(cube)
    cube.select_set(True)
    bpy.context.view_layer.objects.active = cube
    bpy.context.scene.frame_set(7)
    return bpy


def test_export_leaves_the_scene_as_it_was(performed, tmp_path):
    bpy = performed
    before = _scene_state(bpy)
    assert before["body"] == ["Hand.R", "Hand.L"]  # the body leans with both shoulders (exported at rest)
    for name, samples in (("x.glb", 3), ("x.gltf", 1), ("x.fbx", 2)):
        assert bpy.ops.piano.export_performance(filepath=str(tmp_path / name), samples_per_frame=samples) == {
            "FINISHED"
        }
        assert _scene_state(bpy) == before, name
    assert (tmp_path / "x.bin").is_file()  # .gltf: its buffer beside it
    from piano_anim.export_files import read_json

    assert [a["name"] for a in read_json(tmp_path / "x.gltf")["animations"]] == ["small"]


def test_objects_not_shown_are_a_clear_error_and_the_scene_stays(performed, tmp_path):
    bpy = performed
    bpy.data.objects["Hand.L"].hide_set(True)
    before = _scene_state(bpy)
    with pytest.raises(RuntimeError, match="show these objects.*Hand.L"):
        bpy.ops.piano.export_performance(filepath=str(tmp_path / "x.glb"))
    assert _scene_state(bpy) == before
    assert not (tmp_path / "x.glb").exists()


def test_unknown_extension_and_nothing_to_export_are_clear_errors(addon, tmp_path):
    bpy = addon
    bpy.ops.wm.read_homefile(use_empty=True)
    with pytest.raises(RuntimeError, match=r"cannot export to '\.obj': use one of \.glb, \.gltf, \.fbx"):
        bpy.ops.piano.export_performance(filepath=str(tmp_path / "x.obj"))
    with pytest.raises(RuntimeError, match="no piano performance in this file"):
        bpy.ops.piano.export_performance(filepath=str(tmp_path / "x.glb"))
    from piano_anim.blender import scene

    scene.build_scene("M")  # the piano and hands, never animated: still nothing to export
    with pytest.raises(RuntimeError, match="no piano performance in this file"):
        bpy.ops.piano.export_performance(filepath=str(tmp_path / "x.fbx"))
    assert not list(tmp_path.iterdir())


def test_export_is_in_the_file_menu_and_the_panel(addon):
    from piano_anim.blender import addon as ui

    bpy = addon
    assert hasattr(bpy.types, "PIANO_OT_export_performance")
    assert ("TOPBAR_MT_file_export", ui.menu_func_export) in ui.MENUS
    assert ui.PIANO_OT_export_performance.bl_options == {"REGISTER"}


def test_command_line_export(small, tmp_path):
    import subprocess
    import sys

    from piano_anim.export_files import read_json

    out = tmp_path / "small.glb"
    argv = ["animate", str(small), "-o", str(tmp_path / "small.blend"), "--no-audio", "--no-optimise"]
    proc = subprocess.run(
        [sys.executable, "-m", "piano_anim.cli", *argv, "--export", str(out)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert "Exported small.glb" in proc.stdout
    assert [a["name"] for a in read_json(out)["animations"]] == ["small"]
    for bad, message in (("x.obj", "cannot export to '.obj'"), ("x.fbx --export-samples 0", "samples a frame")):
        proc = subprocess.run(
            [sys.executable, "-m", "piano_anim.cli", *argv, "--export", *bad.split()], capture_output=True, text=True
        )
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr
        assert proc.stderr.count("\n") == 1


def test_a_missing_exporter_is_enabled_or_a_clear_error(performed, tmp_path, monkeypatch):
    import addon_utils

    from piano_anim.blender import export

    bpy = performed
    addon_utils.disable("io_scene_gltf2", default_set=False)
    try:
        assert not hasattr(bpy.types, "EXPORT_SCENE_OT_gltf")
        export.export_performance(bpy.context, tmp_path / "x.glb")  # the add-on enabled again
        assert (tmp_path / "x.glb").is_file()
    finally:
        addon_utils.enable("io_scene_gltf2", default_set=False)
    monkeypatch.setitem(export.EXPORTERS, "fbx", ("EXPORT_SCENE_OT_nothing", "io_no_such_addon", "FBX format"))
    with pytest.raises(export.ExportError, match="FBX format exporter is missing: enable the add-on"):
        export.export_performance(bpy.context, tmp_path / "x.fbx")


def test_another_armature_performs_in_place_of_the_hands(performed, tmp_path):
    """The slot of a character's armature: it and the mesh it deforms go, with the keys."""
    from piano_anim.blender import export
    from piano_anim.export_files import read_json

    bpy = performed
    arm = bpy.data.objects.new("Character", bpy.data.armatures.new("Character"))
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    bone = arm.data.edit_bones.new("spine")
    bone.head, bone.tail = (0, -0.4, 0.5), (0, -0.4, 0.9)
    bpy.ops.object.mode_set(mode="OBJECT")
    pb = arm.pose.bones["spine"]
    for frame, angle in ((1, 0.0), (20, 0.3)):
        pb.rotation_quaternion = (1, angle, 0, 0)
        pb.keyframe_insert("rotation_quaternion", frame=frame)
    body = bpy.data.objects.new("CharacterBody", bpy.data.meshes.new("CharacterBody"))
    body.data.from_pydata([(0, -0.4, 0.5), (0, -0.4, 0.9), (0.1, -0.4, 0.7)], [], [(0, 1, 2)])
    body.vertex_groups.new(name="spine").add([0, 1, 2], 1.0, "REPLACE")
    body.modifiers.new("Armature", "ARMATURE").object = arm
    body.parent = arm
    bpy.context.scene.collection.objects.link(body)
    result = export.export_performance(bpy.context, tmp_path / "c.glb", armatures=[arm], scenery=False)
    doc = read_json(result.filepath)
    names = [n.get("name", "") for n in doc["nodes"]]
    assert {"Character", "CharacterBody", "spine", "Key.060"} <= set(names)
    assert not {"Hand.R", "Hand.L", "Hand.R.Mesh", "Piano.Case"} & set(names)
    assert len(doc["animations"]) == 1
    animated = {names[c["target"]["node"]] for c in doc["animations"][0]["channels"]}
    assert "spine" in animated and "Key.060" in animated
