"""The add-on in this bpy session (enabled as the module ``piano_anim``): what it registers,
and animating a file through its operator."""

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DEMO = REPO / "assets" / "demo.mid"

pytestmark = pytest.mark.blender


@pytest.fixture
def empty(addon):
    addon.ops.wm.read_homefile(use_empty=True)
    return addon


def _ours(funcs):
    return [f for f in funcs if f.__module__ == "piano_anim.blender.addon"]


def test_registers_operator_panel_menus_file_handler_and_prefs(addon):
    bpy = addon
    t = bpy.types
    op = t.PIANO_OT_animate_from_midi
    assert op.bl_idname == "piano.animate_from_midi" and op.bl_options == {"REGISTER", "UNDO"}
    props = bpy.ops.piano.animate_from_midi.get_rna_type().properties
    for name in (
        "filepath",
        "filter_glob",
        "hand_size",
        "hand_span",
        "frame_rate",
        "tempo_scale",
        "start_frame",
        "hands",
        "tracks",
        "fingers",
    ):
        assert name in props, name
    assert props["filter_glob"].default == "*.mid;*.midi;*.musicxml;*.xml;*.mxl"
    assert [i.identifier for i in props["hand_size"].enum_items] == ["S", "M", "L", "SPAN"]
    panel = t.PIANO_PT_animate_from_midi
    assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category) == ("VIEW_3D", "UI", "Piano")
    assert panel.bl_label == "Animate from MIDI"
    fh = t.PIANO_FH_midi
    assert (
        fh.bl_import_operator == "piano.animate_from_midi" and fh.bl_file_extensions == ".mid;.midi;.musicxml;.xml;.mxl"
    )
    assert len(_ours(t.TOPBAR_MT_file_import.draw._draw_funcs)) == 1
    assert len(_ours(t.VIEW3D_MT_object_animation.draw._draw_funcs)) == 1
    prefs = bpy.context.preferences.addons["piano_anim"].preferences
    assert prefs.hand_size == "M" and prefs.frame_rate == 30


def test_unregister_removes_everything_and_register_again(addon):
    bpy = addon
    import piano_anim

    piano_anim.unregister()
    try:
        assert not hasattr(bpy.types, "PIANO_OT_animate_from_midi")
        assert not hasattr(bpy.types, "PIANO_FH_midi")
        assert not _ours(bpy.types.TOPBAR_MT_file_import.draw._draw_funcs)
    finally:
        piano_anim.register()
    assert hasattr(bpy.types, "PIANO_OT_animate_from_midi")
    assert len(_ours(bpy.types.TOPBAR_MT_file_import.draw._draw_funcs)) == 1


def test_operator_animates_a_file(empty, small):
    bpy = empty
    assert bpy.ops.piano.animate_from_midi(filepath=str(small), frame_rate=24, start_frame=10) == {"FINISHED"}
    scene = bpy.context.scene
    info = json.loads(bpy.data.texts["piano_performance.json"].as_string())
    assert scene.render.fps == 24 and scene.frame_start == 10 and info["fps"] == 24
    assert scene.frame_end == info["frame_end"] >= 10 + 24 * info["duration_s"]
    assert info["source_name"] == "small.mid" and len(info["notes"]) == 8
    n = info["notes"][0]
    assert set(n) >= {"pitch", "hand", "finger", "start_s", "end_s", "start_frame", "end_frame", "velocity"}
    assert all(x["finger"] in (1, 2, 3, 4, 5) for x in info["notes"])
    assert n["start_frame"] == pytest.approx(10 + 24 * n["start_s"], abs=1e-3)
    # the first note's key is down a little after its onset
    key = bpy.data.objects[f"Key.{n['pitch']:03d}"]
    frame = n["start_frame"] + 0.05 * 24
    scene.frame_set(int(frame), subframe=frame % 1)
    assert key.rotation_euler[0] > 0.5 * key["press_angle"]
    assert "Hand.R" in bpy.data.objects and "Piano Camera" in bpy.data.objects
    # the hands are animated: at each note's onset its finger (as the JSON says) is on
    # its key, and the key is down
    from piano_anim.assets import keyboard as kb
    from piano_anim.blender import scene as sc

    objs = sc.scene_objects()
    assert objs.hands["R"].armature.animation_data.action is not None
    for note in info["notes"]:
        frame = note["start_frame"]
        scene.frame_set(int(frame), subframe=frame % 1)
        pad = objs.hands[note["hand"]].fingertip_world(note["finger"])
        key = objs.piano.keys[note["pitch"]]
        assert abs(pad[0] - kb.key_centre_x(note["pitch"])) < 0.005, note
        assert pad[2] < 0.002, note  # at or below the key top at rest
        assert key.rotation_euler[0] == pytest.approx(key["press_angle"], rel=0.05), note


def test_options_hand_span_tempo_and_hands(empty, small):
    bpy = empty
    bpy.ops.piano.animate_from_midi(
        filepath=str(small), hand_size="SPAN", hand_span=23.0, tempo_scale=2.0, hands="split:C4"
    )
    info = json.loads(bpy.data.texts["piano_performance.json"].as_string())
    assert info["hand_span_cm"] == 23.0 and bpy.data.objects["Hand.R"]["hand_span_cm"] == 23.0
    assert info["tempo_scale"] == 2.0
    bpy.ops.piano.animate_from_midi(filepath=str(small))
    normal = json.loads(bpy.data.texts["piano_performance.json"].as_string())
    assert info["duration_s"] == pytest.approx(normal["duration_s"] / 2, rel=1e-6)
    assert {x["hand"] for x in info["notes"] if x["pitch"] >= 60} == {"R"}
    # The small piece's tracks already put C4 and up in the right hand: a split at E4
    # shows the option is applied (C4 and D4 go to the left hand, E4 and up to the right).
    bpy.ops.piano.animate_from_midi(filepath=str(small), hands="split:E4")
    split = json.loads(bpy.data.texts["piano_performance.json"].as_string())
    assert split["hand_assignment"] == "override"
    hand_of = {x["pitch"]: x["hand"] for x in split["notes"]}
    assert hand_of[60] == hand_of[62] == "L"
    assert {x["hand"] for x in split["notes"] if x["pitch"] >= 64} == {"R"}
    assert {x["hand"] for x in split["notes"] if x["pitch"] < 64} == {"L"}
    assert {x["hand"] for x in normal["notes"] if x["pitch"] in (60, 62)} == {"R"}  # not so without it
    with pytest.raises(RuntimeError, match="bad hand assignment"):
        bpy.ops.piano.animate_from_midi(filepath=str(small), hands="track:x=R")


def test_notices_are_one_warning_and_in_full_in_the_record(empty, tmp_path, capfd, caplog):
    from midi_builder import reassigned_piece

    bpy = empty
    capfd.readouterr()
    with caplog.at_level("INFO", logger="piano_anim"):
        bpy.ops.piano.animate_from_midi(filepath=str(reassigned_piece(tmp_path / "r.mid")), optimise_poses=False)
    warnings = [ln for ln in capfd.readouterr().out.splitlines() if ln.startswith("Warning:")]
    assert warnings == [
        "Warning: 3 notes moved to the other hand, 1 note rolled (struck just after the rest of the chord); "
        "details in the text piano_performance.json (notices)"
    ]
    notices = json.loads(bpy.data.texts["piano_performance.json"].as_string())["notices"]
    assert len(notices) == 4 and "R C3 at 0.000 s: moved to the L hand (span beyond the hand's reach)" in notices
    assert [r.getMessage() for r in caplog.records if r.name == "piano_anim.blender.addon"] == notices


def test_a_bug_is_not_reported_as_bad_input(empty, small, monkeypatch, caplog):
    from piano_anim.blender import performance

    def broken(*args, **kwargs):
        raise KeyError("a bug of ours")

    monkeypatch.setattr(performance, "load", broken)
    with pytest.raises(RuntimeError, match=r"failed \(KeyError: 'a bug of ours'\); the scene was left as it was"):
        empty.ops.piano.animate_from_midi(filepath=str(small))
    (record,) = [r for r in caplog.records if r.name == "piano_anim.blender.addon"]
    assert record.levelname == "ERROR" and record.exc_info[0] is KeyError  # the traceback, in the console


def test_invoke_in_background_with_a_path_runs_it(empty, small):
    bpy = empty
    assert bpy.ops.piano.animate_from_midi("INVOKE_DEFAULT", filepath=str(small)) == {"FINISHED"}
    assert "piano_performance.json" in bpy.data.texts
    with pytest.raises(RuntimeError, match="no MIDI file or MusicXML score given"):
        bpy.ops.piano.animate_from_midi("INVOKE_DEFAULT")
    # defaults come from the preferences (background calls skip invoke); explicit options win
    prefs = bpy.context.preferences.addons["piano_anim"].preferences
    prefs.frame_rate, prefs.hand_size = 48, "L"
    try:
        bpy.ops.piano.animate_from_midi("INVOKE_DEFAULT", filepath=str(small))
        assert bpy.context.scene.render.fps == 48 and bpy.data.objects["Hand.R"]["hand_span_cm"] == 23.5
        bpy.ops.piano.animate_from_midi("INVOKE_DEFAULT", filepath=str(small), frame_rate=25)
        assert bpy.context.scene.render.fps == 25
    finally:
        prefs.frame_rate, prefs.hand_size = 30, "M"


def test_a_musicxml_score_is_animated_by_the_operator_and_by_drag_and_drop(empty, tmp_path):
    """A two-staff score (staff 1 right, staff 2 left; a tie, a written finger) through the
    operator as File > Import runs it, and as a drop on the viewport (INVOKE with the
    path, what PIANO_FH_midi does): the keys its notes name go down under their fingers."""
    from musicxml_builder import backup, note, score, write

    bpy = empty
    fh = bpy.types.PIANO_FH_midi
    assert ".musicxml" in fh.bl_file_extensions.split(";") and ".mxl" in fh.bl_file_extensions.split(";")
    right = note("E5", 4, notations="<technical><fingering>3</fingering></technical>") + note("G5", 4, tie="start")
    path = write(
        tmp_path / "duet.musicxml",
        score(
            right + backup(8) + note("C3", 8, staff=2), note("G5", 4, tie="stop") + backup(4) + note("G3", 4, staff=2)
        ),
    )
    for call in (lambda: bpy.ops.piano.animate_from_midi(filepath=str(path)),
                 lambda: bpy.ops.piano.animate_from_midi("INVOKE_DEFAULT", filepath=str(path))):  # fmt: skip
        assert call() == {"FINISHED"}
        info = json.loads(bpy.data.texts["piano_performance.json"].as_string())
        assert info["source_name"] == "duet.musicxml"
        played = sorted((n["pitch"], n["hand"], n["start_s"], n["end_s"]) for n in info["notes"])
        assert played == [(48, "L", 0.0, 1.0), (55, "L", 1.0, 1.5), (76, "R", 0.0, 0.5), (79, "R", 0.5, 1.5)]
        scene = bpy.context.scene
        from piano_anim.assets import keyboard as kb
        from piano_anim.blender import scene as sc

        objs = sc.scene_objects()
        for n in info["notes"]:
            frame = n["start_frame"] + 0.05 * info["fps"]
            scene.frame_set(int(frame), subframe=frame % 1)
            pad = objs.hands[n["hand"]].fingertip_world(n["finger"])
            assert abs(pad[0] - kb.key_centre_x(n["pitch"])) < 0.005, n
            key = objs.piano.keys[n["pitch"]]
            assert key.rotation_euler[0] > 0.5 * key["press_angle"], n


@pytest.mark.smoke
def test_operator_in_the_default_startup_scene(addon, small):
    """File > Import in Blender's factory startup file (Cube, Camera, Light): the piano is
    animated beside the factory objects, which keep their data and place; the untouched
    cube is hidden, not deleted, and the piano camera takes over from the untouched
    factory camera (blender/first_run.py; tests/test_first_run.py has the other cases)."""
    bpy = addon
    bpy.ops.wm.read_homefile(use_factory_startup=True)  # keeps add-ons, unlike read_factory_settings
    scene = bpy.context.scene
    user = {o.name: (o.type, o.data.name, tuple(o.matrix_world.translation)) for o in bpy.data.objects}
    assert sorted(user) == ["Camera", "Cube", "Light"]
    cube_verts = len(bpy.data.objects["Cube"].data.vertices)
    assert bpy.ops.piano.animate_from_midi(filepath=str(small)) == {"FINISHED"}
    info = json.loads(bpy.data.texts["piano_performance.json"].as_string())
    assert len(info["notes"]) == 8 and all(n["finger"] in (1, 2, 3, 4, 5) for n in info["notes"])
    for side in ("L", "R"):
        assert bpy.data.objects[f"Hand.{side}"].animation_data.action is not None
    pressed = {n["pitch"] for n in info["notes"]}
    animated = {p for p in pressed if bpy.data.objects[f"Key.{p:03d}"].animation_data.action is not None}
    assert animated == pressed
    n = info["notes"][0]
    frame = n["start_frame"] + 0.05 * scene.render.fps
    scene.frame_set(int(frame), subframe=frame % 1)
    key = bpy.data.objects[f"Key.{n['pitch']:03d}"]
    assert key.rotation_euler[0] > 0.5 * key["press_angle"]
    for name, (kind, data, place) in user.items():
        obj = bpy.data.objects[name]
        assert (obj.type, obj.data.name, tuple(obj.matrix_world.translation)) == (kind, data, place), name
        assert obj.users_collection == (scene.collection.children["Collection"],), name
    assert len(bpy.data.objects["Cube"].data.vertices) == cube_verts
    assert scene.camera.name == "Piano Camera" and "Camera" in bpy.data.objects
    assert bpy.data.objects["Cube"].hide_render and not bpy.data.objects["Light"].hide_render
