"""The add-on: operator, sidebar panel, menu entries, drag-and-drop and preferences.

``PIANO_OT_animate_from_midi`` (``bpy.ops.piano.animate_from_midi``) is a thin ImportHelper
operator: it turns its properties into keywords and calls ``performance.load`` (imported
only when it runs, like glTF's and FBX's importers). Bad input ends in ``self.report``
ERROR + ``{'CANCELLED'}``, which script callers receive as a RuntimeError with the
message.

It reads MIDI files and MusicXML scores alike (``score.importer.load_performance`` tells
them apart). Where it shows up: File > Import > Piano Performance (.mid, .musicxml, .mxl),
Object > Animation > Animate from MIDI (both found by F3 menu search), View3D > Sidebar >
Piano > "Animate from MIDI", and dropping a .mid/.midi/.musicxml/.xml/.mxl file on the 3D
viewport (``PIANO_FH_midi``).

Once a performance is in the file: ``PIANO_OT_set_view`` (``piano.set_view``, View >
Cameras > Piano View and the panel's view buttons) re-frames the Piano Camera from another
view (``blender.views``) and makes it the scene camera; ``PIANO_OT_finger_numbers``
(``piano.finger_numbers``, the panel's checkbox and Object > Animation) shows or hides the
finger numbers (``blender.finger_numbers``); ``PIANO_OT_export_performance``
(``piano.export_performance``, File > Export > Piano Performance (.glb/.gltf/.fbx) and the
panel's Export button) writes it to glTF or FBX (``blender.export``).

Your own character playing (``blender.character``): ``blender.character_ui``, registered
with these.
"""

import logging

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..assets.hand_size import MAX_SPAN_CM, MIN_SPAN_CM, PRESETS, REFERENCE_SPAN_CM
from ..export_files import MAX_SAMPLES_PER_FRAME
from .view_presets import DEFAULT_VIEW, VIEWS

log = logging.getLogger(__name__)

# The root package (``piano_anim`` outside Blender, ``bl_ext.<repo>.piano_anim`` inside):
# preferences are keyed by it, and this module lives in its ``blender`` subpackage.
ROOT_PACKAGE = __package__.rpartition(".")[0]

# What the file browser shows and what can be dropped on the viewport: MIDI files and
# MusicXML scores (score.musicxml.SUFFIXES).
FILE_GLOB = "*.mid;*.midi;*.musicxml;*.xml;*.mxl"

HAND_SIZES = tuple(
    (key, name, f"Span {PRESETS[key].span_cm:g} cm (thumb to little finger)")
    for key, name in (("S", "Small"), ("M", "Medium"), ("L", "Large"))
) + (("SPAN", "Span", "A span of your own, in cm"),)


def _hand_size_property(description):
    return EnumProperty(name="Hand Size", items=HAND_SIZES, default="M", description=description)


def _hand_span_property(description):
    return FloatProperty(
        name="Span (cm)", default=REFERENCE_SPAN_CM, min=MIN_SPAN_CM, max=MAX_SPAN_CM, description=description
    )


def _frame_rate_property(description):
    return IntProperty(name="Frame Rate", default=30, min=1, max=240, description=description)


VIEW_ITEMS = tuple((name, v.label, v.description) for name, v in VIEWS.items())


def _view_property(description):
    return EnumProperty(name="View", items=VIEW_ITEMS, default=DEFAULT_VIEW, description=description)


def _finger_numbers_property():
    return BoolProperty(
        name="Finger Numbers",
        default=False,
        description="Show the number of the finger playing each note above the fingertip while the note sounds",
    )


def _sound_property(description):
    return BoolProperty(name="Sound", default=True, description=description)


def _soundfont_property(description):
    return StringProperty(name="Sound Font", default="", subtype="FILE_PATH", description=description)


def preferences(context=None):
    context = context or bpy.context
    addon = context.preferences.addons.get(ROOT_PACKAGE)
    return addon.preferences if addon is not None else None


class PIANO_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ROOT_PACKAGE

    hand_size: _hand_size_property("Default hand size of new performances")
    hand_span: _hand_span_property("Default span when the hand size is 'Span'")
    frame_rate: _frame_rate_property("Default frames per second of new performances")
    sound: _sound_property("New performances get their sound as a sound strip")
    soundfont: _soundfont_property("Default SoundFont 2 file (.sf2) of the sound (empty: the bundled grand piano)")

    def draw(self, context):
        col = self.layout.column()
        col.use_property_split = True
        col.prop(self, "hand_size")
        if self.hand_size == "SPAN":
            col.prop(self, "hand_span")
        col.prop(self, "frame_rate")
        col.prop(self, "sound")
        col.prop(self, "soundfont")


class PIANO_OT_animate_from_midi(bpy.types.Operator, ImportHelper):
    """Animate two hands playing the piano from a MIDI file or a MusicXML score (replaces an earlier performance)"""

    bl_idname = "piano.animate_from_midi"
    bl_label = "Animate from MIDI"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".mid"
    filter_glob: StringProperty(default=FILE_GLOB, options={"HIDDEN"})

    hand_size: _hand_size_property("Size of the pianist's hands (the fingering and the rig follow it)")
    hand_span: _hand_span_property("Thumb to little finger span, when the hand size is 'Span'")
    frame_rate: _frame_rate_property("Frames per second of the scene (keys land on exact sub-frames)")
    tempo_scale: FloatProperty(
        name="Tempo Scale",
        default=1.0,
        min=0.1,
        max=10.0,
        description="Play faster (above 1) or slower (below 1) than written",
    )
    start_frame: IntProperty(
        name="Start Frame", default=1, min=-100000, max=1000000, description="Frame of the file's time 0"
    )
    hands: StringProperty(
        name="Hands",
        default="",
        description="Override the hand assignment: 'track:1=R,track:2=L', "
        "'channel:1=R,channel:2=L' or 'split:C4' (empty: from the file)",
    )
    tracks: StringProperty(
        name="Tracks",
        default="",
        description="Only these tracks (a score's parts), e.g. '1,2' (empty: every piano track or part)",
    )
    fingers: StringProperty(
        name="Fixed Fingers",
        default="",
        description="Fingers to keep on single notes: '[R:|L:]PITCH@SECONDS=FINGER,...', e.g. "
        "'R:C4@0.5=1,L:48@1.5=5' (1 thumb .. 5 little; empty: the planner chooses every finger)",
    )
    optimise_poses: BoolProperty(
        name="Optimise Poses", default=True, description="Smooth the hands' key poses (slower; off for a quick preview)"
    )
    view: _view_property("Where the Piano Camera looks from (framed on the keys played)")
    finger_numbers: _finger_numbers_property()
    sound: _sound_property(
        "Play the performance on a piano sound font into a WAV next to the .blend and add it "
        "as a sound strip (playback syncs to it; renders to video include it)"
    )
    soundfont: _soundfont_property("A SoundFont 2 file (.sf2) to play the notes on (empty: the bundled grand piano)")

    def _defaults_from_preferences(self, context):
        """Hand size, frame rate and sound not given explicitly come from the preferences."""
        prefs = preferences(context)
        if prefs is None:
            return
        for name in ("hand_size", "hand_span", "frame_rate", "sound", "soundfont"):
            if not self.properties.is_property_set(name, ghost=False):
                setattr(self, name, getattr(prefs, name))

    def invoke(self, context, event):
        self._defaults_from_preferences(context)
        if bpy.app.background:  # no file browser without a UI: run (an empty path is an error)
            return self.execute(context)
        if self.filepath:  # dropped on the viewport: the options, then run
            return self.invoke_popup(context) if hasattr(self, "invoke_popup") else self.execute(context)
        return ImportHelper.invoke(self, context, event)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "hand_size")
        if self.hand_size == "SPAN":
            layout.prop(self, "hand_span")
        layout.prop(self, "frame_rate")
        layout.prop(self, "tempo_scale")
        layout.prop(self, "start_frame")
        layout.prop(self, "hands")
        layout.prop(self, "tracks")
        layout.prop(self, "fingers")
        layout.prop(self, "optimise_poses")
        layout.prop(self, "view")
        layout.prop(self, "finger_numbers")
        layout.prop(self, "sound")
        row = layout.row()
        row.enabled = self.sound
        row.prop(self, "soundfont")

    def execute(self, context):
        from . import performance

        self._defaults_from_preferences(context)  # scripts and background calls skip invoke
        keywords = self.as_keywords(ignore=("filter_glob", "filepath", "check_existing"))
        keywords["soundfont"] = bpy.path.abspath(self.soundfont) if self.soundfont else ""
        if keywords.pop("hand_size") == "SPAN":
            keywords["hand_size"] = keywords.pop("hand_span")
        else:
            keywords.pop("hand_span")
            keywords["hand_size"] = self.hand_size
        try:
            result = performance.load(context, self.filepath, **keywords)
        except performance.USER_ERRORS as exc:
            self.report({"ERROR"}, f"Animate from MIDI: {exc}")
            return {"CANCELLED"}
        except Exception as exc:  # a bug of ours, not bad input: say so, keep the traceback in the console
            log.exception("Animate from MIDI failed")
            self.report(
                {"ERROR"}, f"Animate from MIDI failed ({type(exc).__name__}: {exc}); the scene was left as it was"
            )
            return {"CANCELLED"}
        if result.warnings:
            from ..notices import summary

            for notice in result.warnings:
                log.info("%s", notice.message)
            self.report(
                {"WARNING"}, f"{summary(result.warnings)}; details in the text {performance.TEXT_JSON} (notices)"
            )
        self.report({"INFO"}, result.summary())
        return {"FINISHED"}


class PIANO_PT_animate_from_midi(bpy.types.Panel):
    bl_label = "Animate from MIDI"
    bl_idname = "PIANO_PT_animate_from_midi"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Piano"

    def draw(self, context):
        from .scene import COLLECTION, SUMMARY  # what performance.load stored on its collection

        layout = self.layout
        layout.operator(PIANO_OT_animate_from_midi.bl_idname, text="Animate from MIDI...", icon="FILE_SOUND")
        coll = bpy.data.collections.get(COLLECTION)
        info = coll.get(SUMMARY) if coll is not None else None
        if info is not None:
            col = layout.column(align=True)
            col.label(text=f"File: {info.get('source_name', '')}")
            col.label(text=f"{info.get('notes', 0)} notes, {info.get('duration_s', 0):.1f} s")
            col.label(text=f"Frames {info.get('frame_start')}-{info.get('frame_end')} at {info.get('fps')} fps")
            col.label(text=f"Hands: {info.get('hand_size')}")
            from .sound_strip import ours

            strips = ours(context.scene)
            sound = strips[0].sound if strips and getattr(strips[0], "sound", None) else None
            col.label(text=f"Sound: {bpy.path.basename(sound.filepath)}" if sound else "Sound: none", icon="SPEAKER")
            _draw_view_and_numbers(layout, coll)
            layout.operator(PIANO_OT_export_performance.bl_idname, text="Export...", icon="EXPORT")


def _draw_view_and_numbers(layout, coll):
    from .finger_numbers import finger_number_objects
    from .views import CAMERA, VIEW_PROPERTY

    cam = bpy.data.objects.get(CAMERA)
    if cam is not None:
        layout.label(text="View:")
        row = layout.row(align=True)
        current = cam.get(VIEW_PROPERTY)
        for name, label, _ in VIEW_ITEMS:
            row.operator(PIANO_OT_set_view.bl_idname, text=label, depress=name == current).view = name
    shown = bool(finger_number_objects(coll))
    op = layout.operator(
        PIANO_OT_finger_numbers.bl_idname,
        text="Finger Numbers",
        icon="CHECKBOX_HLT" if shown else "CHECKBOX_DEHLT",
        emboss=False,
    )
    op.show = not shown


def _performance_collection(operator):
    """The performance's collection, or None after reporting that there is none."""
    from .scene import COLLECTION

    coll = bpy.data.collections.get(COLLECTION)
    if coll is None:
        operator.report({"ERROR"}, "No piano performance in this file; animate one from a MIDI file first")
    return coll


class PIANO_OT_set_view(bpy.types.Operator):
    """Look at the piano performance from another view (the Piano Camera becomes the scene camera)"""

    bl_idname = "piano.set_view"
    bl_label = "Piano View"
    bl_options = {"REGISTER", "UNDO"}

    view: _view_property("Where the Piano Camera looks from")

    def execute(self, context):
        from . import finger_numbers, views

        cam = bpy.data.objects.get(views.CAMERA)
        if cam is None or not cam.get("piano_anim"):
            self.report({"ERROR"}, f"No {views.CAMERA!r} in this file; animate from a MIDI file first")
            return {"CANCELLED"}
        views.apply_view(cam, self.view)
        context.scene.camera = cam
        for coll in cam.users_collection:
            finger_numbers.face(coll, cam)
        return {"FINISHED"}


class PIANO_OT_finger_numbers(bpy.types.Operator):
    """Show or hide the finger numbers over the fingertips while each note sounds"""

    bl_idname = "piano.finger_numbers"
    bl_label = "Finger Numbers"
    bl_options = {"REGISTER", "UNDO"}

    show: BoolProperty(name="Show", default=True, description="Show (or hide) the finger numbers")

    def execute(self, context):
        import json

        from . import finger_numbers, performance, scene

        coll = _performance_collection(self)
        if coll is None:
            return {"CANCELLED"}
        text = bpy.data.texts.get(performance.TEXT_JSON)
        if self.show and text is None:
            self.report({"ERROR"}, f"No {performance.TEXT_JSON} text in this file; animate again from the MIDI file")
            return {"CANCELLED"}
        finger_numbers.remove_finger_numbers(coll)
        if self.show:
            record = json.loads(text.as_string())  # its frames are at its fps, whatever the scene's now
            finger_numbers.add_finger_numbers(
                scene.scene_objects(), record["notes"], record["fps"], context.scene.camera
            )
        return {"FINISHED"}


class PIANO_OT_export_performance(bpy.types.Operator, ExportHelper):
    """Export the piano performance (hands, arms, keys and pedals, one animation) to glTF 2.0 or FBX"""

    bl_idname = "piano.export_performance"
    bl_label = "Export Piano Performance"
    bl_options = {"REGISTER"}

    filename_ext = ".glb"
    filter_glob: StringProperty(default="*.glb;*.gltf;*.fbx", options={"HIDDEN"})
    file_format: EnumProperty(
        name="Format",
        items=(
            (".glb", "glTF Binary (.glb)", "One file, for game engines and the web"),
            (".gltf", "glTF Separate (.gltf + .bin)", "JSON with the data in a .bin beside it"),
            (".fbx", "FBX (.fbx)", "For other 3D packages"),
        ),
        default=".glb",
        description="File format (the file's extension follows it)",
    )
    samples_per_frame: IntProperty(
        name="Samples per Frame",
        default=1,
        min=1,
        max=MAX_SAMPLES_PER_FRAME,
        description="How often a frame the animation is sampled (more: keys and pads closer between frames, "
        "a larger file)",
    )
    scenery: BoolProperty(name="Piano Case and Bench", default=True, description="Also the piano's case and the bench")

    def check(self, context):
        """The file name's extension follows the chosen format (glTF's exporter does the same)."""
        self.filename_ext = self.file_format
        return ExportHelper.check(self, context)

    def invoke(self, context, event):
        if bpy.app.background:  # no file browser without a UI: run (an empty path is an error)
            return self.execute(context)
        from . import export

        self.filename_ext = self.file_format
        if not self.filepath:  # named after the piece (ExportHelper would name it after the .blend)
            try:
                self.filepath = export.piece_name(export.performance_objects(context.scene)) + self.file_format
            except export.ExportError:
                pass
        return ExportHelper.invoke(self, context, event)

    def execute(self, context):
        from . import export

        if not self.filepath:
            self.report({"ERROR"}, "Export Piano Performance: no file given")
            return {"CANCELLED"}
        try:
            result = export.export_performance(
                context, self.filepath, samples_per_frame=self.samples_per_frame, scenery=self.scenery
            )
        except export.ExportError as exc:
            self.report({"ERROR"}, f"Export Piano Performance: {exc}")
            return {"CANCELLED"}
        except OSError as exc:
            self.report({"ERROR"}, f"Export Piano Performance: cannot write {self.filepath}: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, result.summary())
        return {"FINISHED"}


class PIANO_FH_midi(bpy.types.FileHandler):
    bl_idname = "PIANO_FH_midi"
    bl_label = "Animate from MIDI"
    bl_import_operator = "piano.animate_from_midi"
    bl_file_extensions = ";".join(FILE_GLOB.replace("*", "").split(";"))

    @classmethod
    def poll_drop(cls, context):
        return context.area is not None and context.area.type == "VIEW_3D"


def menu_func_import(self, context):
    self.layout.operator(PIANO_OT_animate_from_midi.bl_idname, text="Piano Performance (.mid, .musicxml, .mxl)")


def menu_func_export(self, context):
    self.layout.operator(PIANO_OT_export_performance.bl_idname, text="Piano Performance (.glb/.gltf/.fbx)")


def menu_func_animation(self, context):
    self.layout.operator(PIANO_OT_animate_from_midi.bl_idname, text="Animate from MIDI", icon="FILE_SOUND")
    self.layout.operator("piano.animate_character", text="Animate Character from MIDI", icon="ARMATURE_DATA")
    self.layout.operator(PIANO_OT_finger_numbers.bl_idname, text="Show Finger Numbers").show = True
    self.layout.operator(PIANO_OT_finger_numbers.bl_idname, text="Hide Finger Numbers").show = False


def menu_func_view(self, context):
    self.layout.operator_menu_enum(PIANO_OT_set_view.bl_idname, "view", text="Piano View")


CLASSES = (
    PIANO_AP_preferences,
    PIANO_OT_animate_from_midi,
    PIANO_OT_set_view,
    PIANO_OT_finger_numbers,
    PIANO_OT_export_performance,
    PIANO_PT_animate_from_midi,
    PIANO_FH_midi,
)
MENUS = (
    ("TOPBAR_MT_file_import", menu_func_import),
    ("TOPBAR_MT_file_export", menu_func_export),
    ("VIEW3D_MT_object_animation", menu_func_animation),
    ("VIEW3D_MT_view_cameras", menu_func_view),
)


def register():
    from .sound_strip import SAVE_HANDLERS

    for cls in CLASSES:
        bpy.utils.register_class(cls)
    for menu, func in MENUS:
        getattr(bpy.types, menu).append(func)
    for when, handler in SAVE_HANDLERS:
        getattr(bpy.app.handlers, when).append(handler)
    from . import character_ui  # its panel sits in ours

    character_ui.register()


def unregister():
    from . import character_ui
    from .sound_strip import SAVE_HANDLERS

    character_ui.unregister()

    for when, handler in SAVE_HANDLERS:
        if handler in getattr(bpy.app.handlers, when):
            getattr(bpy.app.handlers, when).remove(handler)
    for menu, func in reversed(MENUS):
        getattr(bpy.types, menu).remove(func)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
