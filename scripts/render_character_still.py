"""Render docs/character_at_piano.png: a Rigify character playing (Workbench, 1280x720).

.venv/bin/python scripts/render_character_still.py [OUT.png] [--midi FILE.mid] [--time 2.1]
    [--engine CYCLES --samples 16] [--blend OUT.blend]

Rigify's human metarig is generated into a rig (Rigify ships with Blender), given a plain
body (one tapered tube per deform bone, rigidly skinned to it), and plays the piece through
``blender.character.play_on_rig`` (keys on its controls); the still is taken at ``--time``
seconds from the treble side.
"""

import argparse
import sys
import time
from pathlib import Path

import bpy
from mathutils import Matrix, Vector

from piano_anim.blender import character, render

REPO = Path(__file__).resolve().parent.parent
SHARED = REPO.parent / "shared" / "data"
RADII = (  # bone name part -> tube radius at its head (m); the first match wins
    ("f_", 0.0085),
    ("thumb", 0.010),
    ("palm", 0.016),
    ("hand", 0.022),
    ("forearm", 0.040),
    ("upper_arm", 0.050),
    ("shoulder", 0.045),
    ("spine.006", 0.085),
    ("spine.005", 0.040),
    ("spine.004", 0.045),
    ("spine", 0.140),
    ("pelvis", 0.060),
    ("thigh", 0.085),
    ("shin", 0.055),
    ("foot", 0.040),
    ("toe", 0.030),
    ("breast", 0.070),
)


def body(rig):
    """A mesh of one tube per deform bone of ``rig`` (face bones left out), each vertex
    weighted to its bone, with an Armature modifier."""
    import bmesh  # after bpy: the bpy module brings it

    bm = bmesh.new()
    groups = []
    for b in rig.data.bones:
        name = b.name[4:] if b.name.startswith("DEF-") else None
        radius = next((r for key, r in RADII if name and key in name), None)
        if radius is None:
            continue
        head, tail = b.head_local, b.tail_local
        length = (tail - head).length
        ret = bmesh.ops.create_cone(
            bm, cap_ends=True, segments=10, radius1=radius, radius2=radius * 0.85, depth=length * 1.08
        )
        m = Matrix.Translation((head + tail) / 2) @ (tail - head).to_track_quat("Z", "Y").to_matrix().to_4x4()
        bmesh.ops.transform(bm, matrix=m, verts=ret["verts"])
        groups.append((b.name, ret["verts"]))
    bm.verts.index_update()
    groups = [(name, [v.index for v in verts]) for name, verts in groups]
    me = bpy.data.meshes.new("Body")
    bm.to_mesh(me)
    bm.free()
    obj = bpy.data.objects.new("Body", me)
    bpy.context.scene.collection.objects.link(obj)
    for name, verts in groups:
        vg = obj.vertex_groups.new(name=name)
        vg.add(verts, 1.0, "REPLACE")
    obj.parent = rig
    obj.modifiers.new("Armature", "ARMATURE").object = rig
    for p in me.polygons:
        p.use_smooth = True
    return obj


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default=str(REPO / "docs" / "character_at_piano.png"))
    ap.add_argument("--midi", default=str(SHARED / "beringer" / "midi" / "broken_chords_c_major.mid"))
    ap.add_argument("--time", type=float, default=2.1, help="seconds into the piece")
    ap.add_argument("--engine", default="BLENDER_WORKBENCH")
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--blend", help="also save the scene as this .blend")
    args = ap.parse_args(argv)
    bpy.ops.wm.read_homefile(use_empty=True)
    t = time.perf_counter()
    bpy.ops.preferences.addon_enable(module="rigify")
    bpy.ops.object.armature_human_metarig_add()
    meta = bpy.context.active_object
    bpy.ops.pose.rigify_generate()
    rig = bpy.data.objects["rig"]
    meta.hide_set(True)
    meta.hide_render = True
    body(rig)
    print(f"Rigify rig and body in {time.perf_counter() - t:.1f} s")
    result = character.play_on_rig(bpy.context, args.midi, rig, sound=False, optimise_poses=True)
    print(result.load.summary(), f"; {result.keys} keys on the rig", result.timings)
    for o in rig.children:  # Rigify's widgets are not part of the picture
        if o.type != "MESH":
            o.hide_render = True
    widgets = bpy.data.collections.get("WGTS_rig")
    if widgets is not None:
        widgets.hide_render = True
    cam = result.load.objects.camera  # in the keyboard frame (under the Piano Place empty)
    cam.location = Vector((1.5, -1.15, 0.7))
    cam.rotation_euler = (Vector((0.0, -0.36, 0.22)) - cam.location).to_track_quat("-Z", "Y").to_euler()
    cam.data.lens = 30
    bpy.context.scene.camera = cam
    fps = result.load.fps
    f = result.load.frame_start + args.time * fps
    bpy.context.scene.frame_set(int(f), subframe=f - int(f))
    t = time.perf_counter()
    render.render_still(args.out, resolution=(1280, 720), engine=args.engine, samples=args.samples)
    print(f"rendered {args.out} in {time.perf_counter() - t:.2f} s")
    if args.blend:
        bpy.ops.wm.save_as_mainfile(filepath=args.blend)


if __name__ == "__main__":
    main(sys.argv[1:])
