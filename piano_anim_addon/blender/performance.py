"""MIDI file -> animated ``Piano Performance`` in the current scene (glTF-style ``load``).

``load(context, filepath, **options)`` runs the whole pipeline:

    the pure stages (``piano_anim.pipeline.run``: MIDI -> fingering -> key poses -> motion
    curves) -> scene (blender.scene.build_scene; its camera framed on the keys played
    from the chosen view, blender.views; Blender's default scene made way for,
    blender.first_run) -> keyframes (blender.keyframes) -> text blocks (and finger
    numbers, blender.finger_numbers) -> scene frame range and frame rate.

The pure stages run first and touch nothing in the file, so bad input (a corrupt, empty or
drum-only MIDI file, bad options) fails before any change. The Blender stages then build
into new datablocks next to the previous performance (set aside under other names); only
when everything has been written is the previous performance removed. On any error
whatever was created is removed again and the previous performance is put back, so the
user's file is left as it was. Running again replaces the performance and nothing else.

Text blocks written (replaced each run):
    ``piano_performance.json``: source, options, frame range, and per note: pitch, name,
        hand, finger, start/end seconds and frames, velocity.
    ``piano_fingering.txt``: the fingering as PIG text, what ``piano-anim finger`` prints.
The ``Piano Performance`` collection's custom property ``piano_performance``
(``scene.SUMMARY``) holds what the sidebar panel shows: ``source_name``, ``notes`` (count),
``duration_s``, ``frame_start``, ``frame_end``, ``fps``, ``hand_size``.
"""

import json
import logging
import os
import time
from dataclasses import dataclass, field

import bpy

from .. import pipeline
from ..assets import keyboard as kb
from ..score import PianoAnimError
from ..score.constants import CHORD_TOLERANCE
from . import first_run, keyframes, sound_strip, views
from . import scene as scene_mod
from .finger_numbers import add_finger_numbers

log = logging.getLogger(__name__)

TEXT_JSON = "piano_performance.json"
TEXT_PIG = "piano_fingering.txt"
SET_ASIDE = " (replaced)"  # suffix of the previous performance's names while we build


class PerformanceError(PianoAnimError):
    """Input the pipeline cannot animate; the message says why and what to do."""


# Errors that are the user's to fix (reported without a traceback); any other is a bug.
USER_ERRORS = (PianoAnimError, OSError)


@dataclass
class LoadResult:
    filepath: str
    notes: int
    duration: float  # seconds, after the tempo scale
    fps: int
    frame_start: int
    frame_end: int
    hand_span_cm: float
    keyframes: keyframes.KeyframeStats
    timings: dict = field(default_factory=dict)  # stage -> seconds
    objects: object = None  # blender.scene.SceneObjects
    pipeline: object = None  # the pipeline.PipelineResult the scene was built from
    audio: object = None  # sound.AudioFile of the sound strip, None without sound

    @property
    def warnings(self) -> tuple:
        """score.model.Notice of the importer and the fingering: what the record's "notices" lists."""
        return self.pipeline.notices if self.pipeline is not None else ()

    def summary(self) -> str:
        return (
            f"Animated {self.notes} notes of {os.path.basename(self.filepath)}: "
            f"{self.duration:.1f} s, frames {self.frame_start}-{self.frame_end} at {self.fps} fps, "
            f"{self.keyframes.keys} keyframes, {sum(self.timings.values()):.1f} s"
        )


# --- progress --------------------------------------------------------------------------
class _Progress:
    def __init__(self, context, stages, verbose):
        self.wm = getattr(context, "window_manager", None)
        self.stages = stages
        self.verbose = verbose
        self.timings = {}
        self._i = 0
        self._t = None
        self._name = None
        if self.wm is not None:
            self.wm.progress_begin(0, len(stages))

    def step(self, name):
        self._close()
        self._name, self._t = name, time.perf_counter()
        self._i += 1
        if self.wm is not None:
            self.wm.progress_update(self._i - 1)
        if self.verbose:
            log.info("[%d/%d] %s", self._i, len(self.stages), name)

    def _close(self):
        if self._name is not None:
            self.timings[self._name] = time.perf_counter() - self._t
            log.debug("%s took %.2f s", self._name, self.timings[self._name])
            self._name = None

    def end(self):
        self._close()
        if self.wm is not None:
            self.wm.progress_update(len(self.stages))
            self.wm.progress_end()


STAGES = (*pipeline.STAGES, "scene", "keyframes", "text")


# --- the file: names we create, what is in the way, set aside, roll back --------------
def check_names_free():
    """Objects of the user's with the names of ours would be confused with them."""
    taken = [
        n
        for n in scene_mod.our_object_names()
        if (o := bpy.data.objects.get(n)) is not None and not o.get("piano_anim")
    ]
    if taken:
        shown = ", ".join(repr(n) for n in taken[:5]) + (", ..." if len(taken) > 5 else "")
        raise PerformanceError(
            f"the file has objects of its own named like the performance's ({shown}); "
            "rename or delete them, then animate again"
        )


_ID_STORES = (
    "objects",
    "meshes",
    "armatures",
    "cameras",
    "lights",
    "materials",
    "actions",
    "texts",
    "collections",
    "curves",
    "images",
    "node_groups",
)


def _snapshot():
    return {store: {i.as_pointer() for i in getattr(bpy.data, store)} for store in _ID_STORES}


def _created_since(snapshot):
    return [i for store in _ID_STORES for i in getattr(bpy.data, store) if i.as_pointer() not in snapshot[store]]


@dataclass
class _SetAside:
    """The previous performance, renamed out of the way while the new one is built."""

    renamed: list = field(default_factory=list)  # (ID, original name)
    collection: object = None

    @classmethod
    def take(cls):
        aside = cls()
        coll = bpy.data.collections.get(scene_mod.COLLECTION)
        if coll is not None:
            aside.collection = coll
            aside._rename(coll)
            data_users = {}
            for obj in coll.all_objects:
                if obj.get("piano_anim"):
                    aside._rename(obj)
                    if obj.data is not None:
                        data_users[obj.data] = data_users.get(obj.data, 0) + 1
            actions = {
                o.animation_data.action
                for o in coll.all_objects
                if o.get("piano_anim")
                and o.animation_data is not None
                and o.animation_data.action is not None
                and o.animation_data.action.get("piano_anim")
            }
            for action in actions:
                aside._rename(action)
            for data, n in data_users.items():  # data only our objects use (key meshes are shared)
                if n == data.users:
                    aside._rename(data)
        for name in (TEXT_JSON, TEXT_PIG):
            if (t := bpy.data.texts.get(name)) is not None:
                aside._rename(t)
        return aside

    def _rename(self, idb):
        self.renamed.append((idb, idb.name))
        idb.name = idb.name + SET_ASIDE

    def restore(self):
        for idb, name in reversed(self.renamed):
            idb.name = name

    def remove(self, new_collection):
        """Delete the previous performance (objects of the user's in its collection move
        to the new one)."""
        ids = []
        if self.collection is not None:
            for obj in list(self.collection.objects):
                if not obj.get("piano_anim") and obj.name not in new_collection.objects:
                    new_collection.objects.link(obj)
            for child in list(self.collection.children):
                if child.name not in new_collection.children:
                    new_collection.children.link(child)
            objs = [o for o in self.collection.all_objects if o.get("piano_anim")]
            actions = {
                o.animation_data.action
                for o in objs
                if o.animation_data is not None
                and o.animation_data.action is not None
                and o.animation_data.action.get("piano_anim")
            }
            data = {o.data for o in objs if o.data is not None}
            ids += objs + [self.collection]
        else:
            actions, data = set(), set()
        ids += [t for t, _ in self.renamed if isinstance(t, bpy.types.Text)]
        bpy.data.batch_remove(ids)
        leftovers = [d for d in data | actions if d.users == 0]
        if leftovers:
            bpy.data.batch_remove(leftovers)


def _rollback(snapshot, aside, saved_scene, scene):
    created = _created_since(snapshot)
    if created:
        bpy.data.batch_remove(created)
    aside.restore()
    for attr, value in saved_scene.items():
        setattr_path(scene, attr, value)


SCENE_STATE = ("camera", "frame_start", "frame_end", "frame_current", "render.fps", "render.fps_base")


def getattr_path(obj, path):
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def setattr_path(obj, path, value):
    *head, last = path.split(".")
    for part in head:
        obj = getattr(obj, part)
    setattr(obj, last, value)


# --- text blocks -----------------------------------------------------------------------
def performance_record(perf, plan, filepath, fps, start_frame, tempo_scale, span_cm, frame_end, unheld=None) -> dict:
    """The .blend's record of the performance (``piano_performance.json``). A note whose
    key cannot be held to its end (``unheld``: ``PerformanceMotion.unheld``) carries why
    (``hold_reason``) and when its key starts rising (``release_s``)."""
    fingers = plan.finger_of() if plan is not None else {}
    unheld = unheld or {}
    notes = []
    for n in perf.notes:
        hand, finger = fingers.get(n, (n.hand, 0))
        entry = {
            "pitch": n.pitch,
            "name": kb.pitch_name(n.pitch),
            "hand": hand,
            "finger": finger,
            "start_s": round(n.start, 6),
            "end_s": round(n.end, 6),
            "start_frame": round(start_frame + n.start * fps, 4),
            "end_frame": round(start_frame + n.end * fps, 4),
            "velocity": n.velocity,
        }
        if n in unheld:
            entry["hold_reason"] = unheld[n].reason
            entry["release_s"] = round(unheld[n].release_s, 6)
        notes.append(entry)
    return {
        "source": os.path.abspath(filepath),
        "source_name": os.path.basename(filepath),
        "fps": fps,
        "start_frame": start_frame,
        "frame_start": start_frame,
        "frame_end": frame_end,
        "tempo_scale": tempo_scale,
        "hand_size": f"{span_cm:g} cm span",
        "hand_span_cm": span_cm,
        "duration_s": round(perf.duration, 6),
        "hand_assignment": perf.hand_source,
        "notices": [n.message for n in perf.notices + (plan.notices if plan is not None else ())],
        "notes": notes,
    }


def performance_summary(record) -> dict:
    """The figures of ``performance_record`` the sidebar panel shows."""
    return {
        "source_name": record["source_name"],
        "notes": len(record["notes"]),
        "duration_s": record["duration_s"],
        "frame_start": record["frame_start"],
        "frame_end": record["frame_end"],
        "fps": record["fps"],
        "hand_size": record["hand_size"],
    }


def _write_text(name, body):
    text = bpy.data.texts.new(name)
    text.from_string(body)
    return text


# --- the entry point -------------------------------------------------------------------
def load(
    context,
    filepath,
    *,
    hand_size="M",
    frame_rate=30,
    tempo_scale=1.0,
    start_frame=1,
    hands="",
    tracks="",
    chord_tolerance=CHORD_TOLERANCE,
    fingers="",
    optimise_poses=True,
    view=views.DEFAULT_VIEW,
    finger_numbers=False,
    sound=True,
    soundfont="",
    sound_file="",
    scene=None,
    verbose=None,
    after=None,
) -> LoadResult:
    """Animate the MIDI file or MusicXML score ``filepath`` in ``scene`` (default: the context's). Raises one
    of USER_ERRORS for bad input; the file is then left as it was. ``optimise_poses``
    False skips the key-pose optimisation (paper section 5): faster, for previews. ``view``
    is one of ``view_presets.VIEWS``; ``finger_numbers`` shows each note's finger above the
    fingertip (``blender.finger_numbers``); ``fingers`` fixes single notes' fingers
    (score.importer.parse_fixes). ``sound`` puts the played notes on
    ``soundfont`` (.sf2; default the bundled piano) in the scene as a sound strip, its WAV
    at ``sound_file`` (default next to the .blend): blender.sound_strip. ``after(objects,
    result, scene)``, if given, is one more stage inside the rollback, once all is written
    (blender.character puts the performance on the user's rig there); ``result``'s
    ``objects``, ``pipeline`` and frame range are filled in by then."""
    scene = scene or context.scene
    verbose = bpy.app.background if verbose is None else verbose
    if not filepath:
        raise PerformanceError("no MIDI file or MusicXML score given")
    options = pipeline.Options(
        hand_size=hand_size,
        fps=frame_rate,
        tempo_scale=tempo_scale,
        hands=hands,
        tracks=tracks,
        chord_tolerance=chord_tolerance,
        fingers=fingers,
        optimise_poses=optimise_poses,
    )
    views.view(view)  # an unknown view fails here, before any work
    size = options.hand_size
    check_names_free()
    if context.mode != "OBJECT":
        raise PerformanceError("switch to Object Mode first")

    progress = _Progress(context, STAGES, verbose)
    try:
        # pure stages: nothing in the file changes
        pure = pipeline.run(filepath, options, progress.step)
        perf, plan, motion = pure.performance, pure.fingering, pure.motion
        from ..fingering.pig import plan_to_pig

        # Blender stages: build next to the previous performance, swap at the end
        first = first_run.FirstRun.before()  # before anything of this run is in the file
        snapshot = _snapshot()
        saved_scene = {a: getattr_path(scene, a) for a in SCENE_STATE}
        aside = _SetAside.take()
        try:
            progress.step("scene")
            objs = scene_mod.build_scene(size, scene)
            views.apply_view(objs.camera, view, [n.pitch for n in perf.notes])
            first.make_way(scene, objs.camera)  # Blender's default scene: out of the way
            progress.step("keyframes")
            scene.render.fps, scene.render.fps_base = frame_rate, 1.0
            stats = keyframes.write_motion(motion, objs, start_frame=start_frame, fps=frame_rate, scene=scene)
            progress.step("text")
            frame_end = int(start_frame + max(motion.duration, perf.duration) * frame_rate + 0.999)
            record = performance_record(
                perf, plan, filepath, frame_rate, start_frame, tempo_scale, size.span_cm, frame_end, motion.unheld
            )
            _write_text(TEXT_JSON, json.dumps(record, indent=1))
            _write_text(TEXT_PIG, plan_to_pig(plan))
            objs.collection[scene_mod.SUMMARY] = performance_summary(record)
            if finger_numbers:
                add_finger_numbers(objs, record["notes"], frame_rate, scene.camera)
            scene.frame_start, scene.frame_end = start_frame, frame_end
            scene.frame_current = start_frame
            audio = sound_strip.update(scene, perf, start_frame, filepath, sound, soundfont, sound_file)
            result = LoadResult(
                filepath,
                len(perf.notes),
                perf.duration,
                frame_rate,
                start_frame,
                frame_end,
                size.span_cm,
                stats,
                progress.timings,
                objs,
                pure,
                audio,
            )
            if after is not None:
                progress.step("character")
                after(objs, result, scene)
            aside.remove(objs.collection)
        except BaseException:
            first.undo()
            _rollback(snapshot, aside, saved_scene, scene)
            raise
    finally:
        progress.end()
    scene.frame_set(start_frame)
    if verbose:
        log.info("%s", result.summary())
    return result
