"""The add-on's side of "your own character plays" (``blender.character``).

``PIANO_OT_animate_character`` (``piano.animate_character``; Object > Animation > Animate
Character from MIDI, the entry ``blender.addon``'s menu adds, found by F3 menu search, and the sidebar's Piano > Animate from MIDI >
Your Character panel): a MIDI file played by the armature picked in the panel
(``Scene.piano_character``, else the active armature), thin over
``character.play_on_rig``. The panel also holds where the piano goes and the bone names:
a preset, or the armature's own editable map (``Object.piano_bone_map``, one row per role
of ``blender.bone_map``; ``PIANO_OT_bone_map_fill`` fills it from a preset or the bones
detected, ``PIANO_OT_bone_map_clear`` empties it: then the preset applies again).
"""

import logging

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, PointerProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import bone_map as bm
from .addon import _frame_rate_property, _sound_property, _view_property

log = logging.getLogger(__name__)

PRESET_ITEMS = (("AUTO", "Detect", "The preset whose bone names the armature has"),) + tuple(
    (p.name, p.label, f"{p.label} bone names") for p in bm.PRESETS.values()
)
PLACE_ITEMS = (
    ("piano", "Move the Piano", "Put the piano before the character's shoulders"),
    ("character", "Move the Character", "Put the character's root where the piano's player sits"),
)


class PIANO_PG_bone_map_item(bpy.types.PropertyGroup):
    role: StringProperty(name="Role", description="Our name for the bone (blender.bone_map), with its side")
    bone: StringProperty(name="Bone", description="The armature's bone for this role (empty: none)")


def _is_armature(self, obj):
    return obj.type == "ARMATURE" and not obj.get("piano_anim")


def _picked(context):
    obj = context.scene.piano_character
    if obj is None and context.active_object is not None and context.active_object.type == "ARMATURE":
        obj = context.active_object
    return obj if obj is not None and not obj.get("piano_anim") else None


def _picked_or_report(operator, context):
    arm = _picked(context)
    if arm is None:
        operator.report({"ERROR"}, f"{operator.bl_label}: pick an armature in the panel (or make one active)")
    return arm


class PIANO_OT_animate_character(bpy.types.Operator, ImportHelper):
    """Animate your character playing the piano from a MIDI file: its hands measured, the
    fingering planned for them, keys on its finger and hand bones"""

    bl_idname = "piano.animate_character"
    bl_label = "Animate Character from MIDI"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".mid"
    filter_glob: StringProperty(default="*.mid;*.midi", options={"HIDDEN"})
    rig: StringProperty(
        name="Character", description="The armature's name (empty: the panel's pick, else the active one)"
    )
    bone_map: EnumProperty(name="Bone Names", items=PRESET_ITEMS, default="AUTO")
    place: EnumProperty(name="Place", items=PLACE_ITEMS, default="piano")
    frame_rate: _frame_rate_property("Frames per second of the scene")
    optimise_poses: BoolProperty(name="Optimise Poses", default=True, description="Smooth the key poses (slower)")
    view: _view_property("Where the Piano Camera looks from")
    sound: _sound_property("Add the performance's sound as a sound strip")

    def invoke(self, context, event):
        scene = context.scene
        for name in ("bone_map", "place"):
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(scene, f"piano_character_{name}"))
        if bpy.app.background:
            return self.execute(context)
        return ImportHelper.invoke(self, context, event)

    def execute(self, context):
        from . import character, performance

        rig = bpy.data.objects.get(self.rig) if self.rig else _picked_or_report(self, context)
        if rig is None:
            if self.rig:
                self.report({"ERROR"}, f"{self.bl_label}: no object named {self.rig!r}")
            return {"CANCELLED"}
        try:
            result = character.play_on_rig(
                context,
                self.filepath,
                rig,
                bone_map=None if self.bone_map == "AUTO" else self.bone_map,
                place=self.place,
                frame_rate=self.frame_rate,
                optimise_poses=self.optimise_poses,
                view=self.view,
                sound=self.sound,
            )
        except performance.USER_ERRORS as exc:
            self.report({"ERROR"}, f"Animate Character: {exc}")
            return {"CANCELLED"}
        except Exception as exc:  # a bug of ours: keep the traceback in the console
            log.exception("Animate Character failed")
            self.report(
                {"ERROR"}, f"Animate Character failed ({type(exc).__name__}: {exc}); the scene was left as it was"
            )
            return {"CANCELLED"}
        if result.out_of_reach:
            self.report({"WARNING"}, f"{result.out_of_reach} samples where the arm could not reach the wrist")
        if result.clamped:
            self.report({"WARNING"}, result.limits_warning())
        self.report({"INFO"}, f"{rig.name}: {result.load.summary()}, {result.keys} keys on the character")
        return {"FINISHED"}


class PIANO_OT_bone_map_fill(bpy.types.Operator):
    """Fill the armature's bone map from the preset (or the names detected), to edit"""

    bl_idname = "piano.bone_map_fill"
    bl_label = "Fill Bone Map"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        arm = _picked_or_report(self, context)
        if arm is None:
            return {"CANCELLED"}
        names = [b.name for b in arm.data.bones]
        preset = context.scene.piano_character_bone_map
        try:
            found = bm.detect(names, arm.name) if preset == "AUTO" else bm.from_preset(preset, names, arm.name)
            rows = dict(found.pairs())
        except bm.BoneMapError as exc:  # fill what there is: the user maps the rest
            self.report({"WARNING"}, str(exc))
            rows = {}
        arm.piano_bone_map.clear()
        for side in bm.SIDES:
            for role in bm.ROLES:
                item = arm.piano_bone_map.add()
                item.role, item.bone = f"{role}.{side}", rows.get(f"{role}.{side}", "")
        return {"FINISHED"}


class PIANO_OT_bone_map_clear(bpy.types.Operator):
    """Empty the armature's bone map (the preset applies again)"""

    bl_idname = "piano.bone_map_clear"
    bl_label = "Clear Bone Map"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        arm = _picked_or_report(self, context)
        if arm is None:
            return {"CANCELLED"}
        arm.piano_bone_map.clear()
        return {"FINISHED"}


class PIANO_PT_character(bpy.types.Panel):
    bl_label = "Your Character"
    bl_idname = "PIANO_PT_character"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Piano"
    bl_parent_id = "PIANO_PT_animate_from_midi"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout, scene = self.layout, context.scene
        layout.use_property_split = True
        layout.prop(scene, "piano_character")
        layout.prop(scene, "piano_character_place")
        layout.prop(scene, "piano_character_bone_map")
        layout.operator(
            PIANO_OT_animate_character.bl_idname, text="Animate Character from MIDI...", icon="ARMATURE_DATA"
        )
        arm = _picked(context)
        if arm is None:
            return
        row = layout.row(align=True)
        row.operator(PIANO_OT_bone_map_fill.bl_idname, text="Edit Bone Map")
        row.operator(PIANO_OT_bone_map_clear.bl_idname, text="", icon="X")
        if len(arm.piano_bone_map):
            col = layout.column(align=True)
            for item in arm.piano_bone_map:
                col.prop_search(item, "bone", arm.data, "bones", text=item.role)


CLASSES = (
    PIANO_PG_bone_map_item,
    PIANO_OT_animate_character,
    PIANO_OT_bone_map_fill,
    PIANO_OT_bone_map_clear,
    PIANO_PT_character,
)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Object.piano_bone_map = CollectionProperty(type=PIANO_PG_bone_map_item)
    bpy.types.Scene.piano_character = PointerProperty(
        name="Character", type=bpy.types.Object, poll=_is_armature, description="The armature that plays"
    )
    bpy.types.Scene.piano_character_place = EnumProperty(name="Place", items=PLACE_ITEMS, default="piano")
    bpy.types.Scene.piano_character_bone_map = EnumProperty(name="Bone Names", items=PRESET_ITEMS, default="AUTO")


def unregister():
    for name in ("piano_character", "piano_character_place", "piano_character_bone_map"):
        delattr(bpy.types.Scene, name)
    del bpy.types.Object.piano_bone_map
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
