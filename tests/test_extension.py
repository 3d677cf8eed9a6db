"""The extension zip: built with Blender's builder from the staging tree, installed with
``extensions.package_install_files`` into a fresh, isolated bpy session (a subprocess with
its own BLENDER_USER_RESOURCES), enabled, and used through its operator."""

import importlib.util
import json
import os
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "scripts"))
import build_extension  # noqa: E402

pytestmark = [pytest.mark.blender, pytest.mark.smoke]


@pytest.fixture(scope="session")
def extension_zip(tmp_path_factory):
    """The extension for this platform, built offline (wheels from build/wheels/ or this venv)."""
    pytest.importorskip("bpy")
    out = tmp_path_factory.mktemp("ext")
    zips = build_extension.build(out, local=True, cache=REPO / "build" / "wheels")
    assert len(zips) == 1
    return zips[0]


def test_manifest_is_what_blender_wants():
    m = tomllib.loads((REPO / "blender_manifest.toml").read_text())
    assert m["schema_version"] == "1.0.0" and m["id"] == "piano_anim" and m["type"] == "add-on"
    assert m["blender_version_min"] == "4.2.0" and m["license"] == ["SPDX:GPL-3.0-or-later"]
    assert "files" in m["permissions"]
    wheels = [Path(w).name for w in m["wheels"]]
    assert not [w for w in wheels if w.startswith("numpy")]
    for name in ("mido", "packaging", "networkx"):
        assert any(w.startswith(f"{name}-") for w in wheels)
    # scipy for Python 3.11 and 3.13 on every platform of the manifest
    plats = {
        (build_extension.wheel_platform(w), build_extension.parse_wheel(w)[2]) for w in wheels if w.startswith("scipy-")
    }
    assert plats == {(p, py) for p in m["platforms"] for py in ("cp311", "cp313")}


def test_zip_holds_one_package_with_relative_subpackages(extension_zip):
    with zipfile.ZipFile(extension_zip) as zf:
        names = set(zf.namelist())
        manifest = tomllib.loads(zf.read("blender_manifest.toml").decode())
    for path in (
        "__init__.py",
        "blender/addon.py",
        "blender/keyframes.py",
        "blender/performance.py",
        "score/__init__.py",
        "fingering/planner.py",
        "posing/model.py",
        "motion/model.py",
        "assets/keyboard.py",
    ):
        assert path in names, path
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
    wheels = {n for n in names if n.startswith("wheels/")}
    assert {Path(w).name.split("-")[0] for w in wheels} == {"mido", "packaging", "networkx", "scipy"}
    assert sorted(f"./{w}" for w in wheels) == sorted(manifest["wheels"])
    assert manifest["platforms"] == [build_extension.this_platform()]


INSTALL = textwrap.dedent(r"""
    import json, sys, time
    import bpy, addon_utils
    zip_path, midi, bad, score = sys.argv[1:5]
    out = {}
    t = time.perf_counter()
    out["install"] = sorted(bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True))
    out["install_s"] = time.perf_counter() - t
    mod = "bl_ext.user_default.piano_anim"
    out["enabled"] = mod in bpy.context.preferences.addons
    out["prefs"] = bpy.context.preferences.addons[mod].preferences.bl_rna.identifier
    out["classes"] = {c: hasattr(bpy.types, c) for c in (
        "PIANO_OT_animate_from_midi", "PIANO_PT_animate_from_midi", "PIANO_FH_midi")}
    fh = bpy.types.PIANO_FH_midi
    out["file_handler"] = [fh.bl_import_operator, fh.bl_file_extensions]
    out["menus"] = {m: [f.__module__ for f in getattr(bpy.types, m).draw._draw_funcs if f.__module__.startswith(mod)]
                    for m in ("TOPBAR_MT_file_import", "VIEW3D_MT_object_animation")}
    site = ".local/lib/python{}.{}/site-packages".format(*sys.version_info[:2])
    out["site"] = sorted(__import__("os").listdir(bpy.utils.user_resource("EXTENSIONS", path=site)))
    out["objects_before"] = len(bpy.data.objects)
    try:
        bpy.ops.piano.animate_from_midi(filepath=bad)
        out["bad"] = "no error"
    except RuntimeError as exc:
        out["bad"] = str(exc)
    out["objects_after_bad"] = len(bpy.data.objects)
    t = time.perf_counter()
    out["animate"] = sorted(bpy.ops.piano.animate_from_midi(filepath=midi, frame_rate=24))
    out["animate_s"] = time.perf_counter() - t
    out["keys_animated"] = sum(1 for o in bpy.data.objects if o.name.startswith("Key.") and o.animation_data and o.animation_data.action)
    out["text"] = json.loads(bpy.data.texts["piano_performance.json"].as_string())["fps"]
    out["modules"] = sorted(m for m in sys.modules if m.endswith(".fingering.planner"))
    out["score"] = sorted(bpy.ops.piano.animate_from_midi(filepath=score, frame_rate=24))
    out["score_notes"] = [n["pitch"] for n in json.loads(bpy.data.texts["piano_performance.json"].as_string())["notes"]]
    import scipy, mido, networkx
    out["wheel_modules"] = [m.__file__ for m in (scipy, mido, networkx)]
    out["venv_package"] = "piano_anim" in sys.modules
    print("RESULT" + json.dumps(out))
""")


def test_install_enable_and_animate_in_a_fresh_blender(extension_zip, tmp_path):
    from midi_builder import notes, track, write

    midi = write(
        tmp_path / "four.mid",
        [
            track(notes([(60, 0, 240), (64, 240, 480), (67, 480, 960)]), name="Right"),
            track(notes([(48, 0, 960)]), name="Left"),
        ],
    )
    script = tmp_path / "install.py"
    script.write_text(INSTALL)
    bad = tmp_path / "bad.mid"
    bad.write_bytes(b"not midi at all")
    from musicxml_builder import backup, note, score

    two_staves = tmp_path / "two.musicxml"
    two_staves.write_text(score(note("E5", 4) + backup(4) + note("C3", 4, staff=2)))
    # Like Blender's own Python: bpy and numpy, nothing else of this venv (no scipy, mido,
    # networkx, no editable piano_anim), so the extension must bring its wheels.
    only = tmp_path / "site"
    only.mkdir()
    bpy_dir = Path(importlib.util.find_spec("bpy").origin).parent
    for name in ("bpy", "numpy", "numpy.libs"):
        if (bpy_dir.parent / name).exists():
            (only / name).symlink_to(bpy_dir.parent / name)
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"), PYTHONPATH=str(only))
    proc = subprocess.run(
        [sys.executable, "-S", str(script), str(extension_zip), str(midi), str(bad), str(two_staves)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")), None)
    assert line, proc.stdout[-3000:] + proc.stderr[-3000:]
    r = json.loads(line[len("RESULT") :])
    assert r["install"] == ["FINISHED"] and r["enabled"]
    assert r["prefs"] == "PIANO_AP_preferences"
    assert all(r["classes"].values()), r["classes"]
    assert r["file_handler"] == ["piano.animate_from_midi", ".mid;.midi;.musicxml;.xml;.mxl"]
    assert all(len(v) == 1 for v in r["menus"].values()), r["menus"]
    # the wheels went to the shared extension site-packages; numpy did not
    names = " ".join(r["site"])
    for pkg in ("scipy", "mido", "networkx", "packaging"):
        assert pkg in names
    assert "numpy" not in names
    # a bad file: a clear error for the script caller, nothing created
    assert "not a MIDI file" in r["bad"] and r["objects_after_bad"] == r["objects_before"]
    # a real file: animated by the installed code, not by the venv's piano_anim
    assert r["animate"] == ["FINISHED"] and r["keys_animated"] == 4 and r["text"] == 24
    assert r["score"] == ["FINISHED"] and sorted(r["score_notes"]) == [48, 76]  # a MusicXML score, too
    assert r["modules"] == ["bl_ext.user_default.piano_anim.fingering.planner"] and not r["venv_package"]
    site = str(tmp_path / "user" / "extensions" / ".local")
    assert all(f.startswith(site) for f in r["wheel_modules"]), r["wheel_modules"]
    print(f"\ninstall {r['install_s']:.2f} s, animate {r['animate_s']:.2f} s")
