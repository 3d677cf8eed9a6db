"""The performance in the scene -> a glTF 2.0 (.glb / .gltf) or FBX file, through
Blender's own exporters (glTF-style ``export_performance``; the operator is thin).

What is exported (``performers``): the armatures that perform (by default the characters
the performance plays on, ``character.characters``, else the hands ``Hand.R`` /
``Hand.L``; ``armatures`` names them otherwise) with the
meshes they deform (the hands and arms, the pianist's body), the piano's ``Piano`` root
with its 88 keys and 3 pedals, and with ``scenery`` the piano's case and the bench. Not
the camera, lights, floor or finger numbers.

glTF: one animation (clip) for the whole performance, named after the piece: the
exporter's ``SCENE`` mode bakes the scene as it plays (IK and constraints included,
every armature and key in one clip), not split by object; deform bones only (the IK
targets, poles and spread bones are baked into them); constant channels dropped; the
clip renamed afterwards (``export_files``), as the exporter names it after the scene; its
time 0 is the scene's first frame, the music's time 0. FBX: one take, the scene's frame
range baked the same way, named after the piece too (the scene renamed while it is
written); its times are the frames' own, frame 1 at 1/fps (Blender's FBX importer adds
its ``anim_offset`` of 1 frame).

Sampling: once a frame by default. A key goes down in about a frame, so between samples
a game engine interpolates; ``samples_per_frame`` > 1 samples finer: glTF through the
scene's time stretching (``frame_map_old/new``, with the frame rate and range scaled
alike, so the clip's times stay the scene's), FBX through its own ``bake_anim_step``.

The user's scene is left as it was: selection, active object, frame, time stretching and
a multi-armature mesh's modifiers are put back, also on error.
"""

import logging
import os
import time
from contextlib import contextmanager
from dataclasses import dataclass

import bpy

from ..export_files import ExportError, check_samples_per_frame, export_format, read_json, rename_animations
from . import scene as scene_mod

log = logging.getLogger(__name__)

# exporter -> (operator class, the add-on that has it, its name in Preferences > Add-ons)
EXPORTERS = {
    "gltf": ("EXPORT_SCENE_OT_gltf", "io_scene_gltf2", "glTF 2.0 format"),
    "fbx": ("EXPORT_SCENE_OT_fbx", "io_scene_fbx", "FBX format"),
}


@dataclass(frozen=True)
class ExportResult:
    filepath: str
    format: str  # "gltf" or "fbx"
    clip: str  # the animation's name
    objects: int
    frames: tuple  # (first, last) scene frame
    samples_per_frame: int
    size: int  # bytes (.gltf: with its .bin)
    seconds: float

    def summary(self) -> str:
        return (
            f"Exported {os.path.basename(self.filepath)} ({self.format}, clip {self.clip!r}): "
            f"{self.objects} objects, frames {self.frames[0]}-{self.frames[1]}, "
            f"{self.samples_per_frame} sample(s) a frame, {self.size / 1e6:.2f} MB, {self.seconds:.1f} s"
        )


def ensure_exporter(kind):
    """Blender's exporter ``kind`` ("gltf" / "fbx"), enabling its add-on if it is off."""
    cls, module, label = EXPORTERS[kind]
    if not hasattr(bpy.types, cls):
        import addon_utils

        addon_utils.enable(module, default_set=False)
    if not hasattr(bpy.types, cls):
        raise ExportError(f"Blender's {label} exporter is missing: enable the add-on {label!r} ({module})")
    return getattr(bpy.ops.export_scene, kind)


def piece_name(objs) -> str:
    """The clip's name: the MIDI file's name without its extension."""
    info = objs.collection.get(scene_mod.SUMMARY)
    name = info.get("source_name", "") if info is not None else ""
    return os.path.splitext(name)[0] or "Piano Performance"


def performance_objects(scene=None):
    """The performance's ``scene.SceneObjects``, or ExportError if the file has none."""
    try:
        objs = scene_mod.scene_objects(scene)
    except (LookupError, KeyError):
        objs = None
    if objs is None or objs.collection.get(scene_mod.SUMMARY) is None:
        raise ExportError("no piano performance in this file to export; animate one from a MIDI file first")
    return objs


def deformed_meshes(armatures) -> list:
    """Mesh objects an Armature modifier of which deforms with one of ``armatures``."""
    arms = set(armatures)
    return [
        o
        for o in bpy.data.objects
        if o.type == "MESH" and any(m.type == "ARMATURE" and m.object in arms for m in o.modifiers)
    ]


def performers(objs, armatures=None, scenery=True) -> list:
    """The objects to export (see the module docstring); ``armatures`` default to the hands."""
    arms = list(armatures) if armatures is not None else [rig.armature for rig in objs.hands.values()]
    piano = objs.piano
    out = arms + deformed_meshes(arms) + [piano.root, *piano.keys.values(), *piano.pedals.values()]
    if scenery:
        out += [o for o in (piano.case, objs.bench) if o is not None]
    return list(dict.fromkeys(out))


def _multi_armature_modifiers(objects):
    """Armature modifiers of meshes deformed by more than one armature: a glTF mesh has one
    skin, so such a mesh (the pianist's body, leaning with both shoulders) goes at rest."""
    out = []
    for o in objects:
        mods = [m for m in getattr(o, "modifiers", ()) if m.type == "ARMATURE" and m.object is not None]
        if len({m.object for m in mods}) > 1:
            out += mods
    return out


@contextmanager
def _selected_only(context, objects):
    """Exactly ``objects`` selected while the block runs; the user's selection after."""
    layer = context.view_layer
    selected = [o for o in layer.objects if o.select_get()]
    active = layer.objects.active
    try:
        for o in selected:
            o.select_set(False)
        missing = []
        for o in objects:
            if o.name in layer.objects:
                o.select_set(True)
            if not o.select_get():
                missing.append(o.name)
        if missing:
            shown = ", ".join(missing[:4]) + (", ..." if len(missing) > 4 else "")
            raise ExportError(f"show these objects in the view layer to export them: {shown}")
        yield
    finally:
        for o in layer.objects:
            o.select_set(o in selected)
        layer.objects.active = active


@contextmanager
def _detached(modifiers):
    objects = [m.object for m in modifiers]
    try:
        for m in modifiers:
            m.object = None
        yield
    finally:
        for m, o in zip(modifiers, objects):
            m.object = o


@contextmanager
def _renamed(scene, name):
    """The scene named ``name`` while the block runs (FBX names its take after the scene);
    yields the name it got (Blender adds a number if another scene has it)."""
    saved = scene.name
    try:
        scene.name = name
        yield scene.name
    finally:
        scene.name = saved


@contextmanager
def _time_stretched(scene, factor):
    """``factor`` scene frames a frame of the performance (1: as it is)."""
    r = scene.render
    saved = (r.fps, r.frame_map_old, r.frame_map_new, scene.frame_start, scene.frame_end)
    try:
        if factor > 1:
            r.frame_map_old, r.frame_map_new = 1, factor
            r.fps *= factor
            scene.frame_end = scene.frame_end * factor  # the end first: the start cannot pass it
            scene.frame_start = scene.frame_start * factor
        yield
    finally:
        r.fps, r.frame_map_old, r.frame_map_new, scene.frame_start, scene.frame_end = saved


def _export_gltf(operator, filepath, file_format, samples, scene):
    with _time_stretched(scene, samples):
        operator(
            filepath=filepath,
            export_format=file_format,
            use_selection=True,
            export_apply=True,  # the subdivided surface as it renders (the armature stays a skin)
            export_animations=True,
            export_animation_mode="SCENE",
            export_anim_scene_split_object=False,
            export_force_sampling=True,
            export_frame_step=1,
            export_anim_slide_to_zero=True,  # the clip's time 0 is the music's (the scene's first frame)
            export_def_bones=True,
            export_optimize_animation_size=True,
            export_cameras=False,
            export_lights=False,
        )


def _export_fbx(operator, filepath, samples):
    operator(
        filepath=filepath,
        use_selection=True,
        object_types={"ARMATURE", "MESH", "EMPTY"},
        use_mesh_modifiers=True,
        use_armature_deform_only=True,  # and the bones between them (the spread bones)
        add_leaf_bones=False,
        bake_anim=True,
        bake_anim_use_all_bones=True,
        bake_anim_use_nla_strips=False,
        bake_anim_use_all_actions=False,
        bake_anim_force_startend_keying=True,
        bake_anim_step=1.0 / samples,
        bake_anim_simplify_factor=0.1,  # drops the still stretches (a fifth of the file); pads within 0.03 mm
    )


def _size(filepath, kind):
    size = os.path.getsize(filepath)
    if kind == "gltf" and filepath.lower().endswith(".gltf"):
        for buf in read_json(filepath).get("buffers", []):
            uri = buf.get("uri", "")
            path = os.path.join(os.path.dirname(filepath), uri)
            if uri and not uri.startswith("data:") and os.path.isfile(path):
                size += os.path.getsize(path)
    return size


def export_performance(
    context, filepath, *, samples_per_frame=1, scenery=True, armatures=None, scene=None
) -> ExportResult:
    """Export the performance of ``scene`` (default the context's) to ``filepath`` (.glb,
    .gltf or .fbx). ``armatures``: the armature objects that perform (default the hands);
    ``scenery``: also the piano's case and the bench. Raises ExportError (a PianoAnimError)
    for what the user can fix; the scene is left as it was."""
    t0 = time.perf_counter()
    scene = scene or context.scene
    if scene != context.scene:
        raise ValueError("Blender's exporters export the context's scene")
    kind, file_format = export_format(filepath)
    samples = check_samples_per_frame(samples_per_frame)
    objs = performance_objects(scene)
    if armatures is None:
        from .character import characters

        armatures = characters(scene) or None
    objects = performers(objs, armatures, scenery)
    operator = ensure_exporter(kind)
    if context.mode != "OBJECT":
        raise ExportError("switch to Object Mode first")
    filepath = os.path.abspath(str(filepath))
    os.makedirs(os.path.dirname(filepath), exist_ok=True)
    clip = piece_name(objs)
    frame = scene.frame_current
    try:
        with _selected_only(context, objects), _detached(_multi_armature_modifiers(objects)):
            if kind == "gltf":
                _export_gltf(operator, filepath, file_format, samples, scene)
            else:
                with _renamed(scene, clip) as clip:
                    _export_fbx(operator, filepath, samples)
    except RuntimeError as exc:  # the exporter reported an error
        raise ExportError(f"Blender's exporter failed: {exc}") from None
    finally:
        scene.frame_set(frame)
    if kind == "gltf":
        rename_animations(filepath, clip)
    result = ExportResult(
        filepath,
        kind,
        clip,
        len(objects),
        (scene.frame_start, scene.frame_end),
        samples,
        _size(filepath, kind),
        time.perf_counter() - t0,
    )
    log.info("%s", result.summary())
    return result
