"""Which bones of a user's armature are its hands: a map from our roles to its bone names.

Roles (``s`` is ``R`` or ``L``; the add-on's own hands use the first three columns' names):
    ``hand.s``          the bone whose frame is the hand: its head is the wrist, the
                        fingers hang under it (deform or not).
    ``hand_control.s``  the bone keyed for the wrist (optional, default ``hand.s``), e.g.
                        Rigify's IK control ``hand_ik.s``: it carries ``hand.s`` rigidly.
    ``upper_arm.s``, ``forearm.s``   the arm of a plain skeleton, posed by a two-bone IK
                        solve when ``hand_control.s`` hangs under it.
    ``thumb.01.s`` .. ``f_pinky.03.s``   the three chain bones of each finger (keyed).
    ``tip.<finger>.s``  the bone whose tail is the finger's pad (optional, default the
                        ``.03`` bone), e.g. Rigify's deform ``DEF-f_index.03.s``.
Plus a switch (bone, custom property, value) set while playing, e.g. Rigify's
``upper_arm_parent.s["IK_FK"] = 0`` (IK).

Presets (``PRESETS``) for a Rigify-generated rig, a Rigify metarig (and the add-on's own
hands), Mixamo and the MPFB2 / MakeHuman default rig; ``detect`` picks the preset whose
bones an armature has; a map the user edited (``blender.addon``'s bone map on the object)
goes through ``from_pairs``. Plain Python: bone names in, names out.
"""

from dataclasses import dataclass, field

from ..assets.hand_geometry import RIG_NAMES
from ..score import PianoAnimError

SIDES = ("R", "L")
CHAIN_ROLES = tuple(f"{f}.0{k}" for f in RIG_NAMES for k in (1, 2, 3))
REQUIRED_ROLES = ("hand", *CHAIN_ROLES)
OPTIONAL_ROLES = ("hand_control", "upper_arm", "forearm", *(f"tip.{f}" for f in RIG_NAMES))
ROLES = REQUIRED_ROLES + OPTIONAL_ROLES


class BoneMapError(PianoAnimError):
    """An armature whose hand bones cannot be found; the message names the missing ones."""


@dataclass(frozen=True)
class Preset:
    """Bone names per role, ``{s}`` for the side letter (R/L), ``{Side}`` for Right/Left."""

    name: str
    label: str
    bones: dict
    switch: tuple = ()  # (bone, property, value), names with {s}
    # a bone only this kind of rig has (for ``detect``), with {s}
    marker: str = ""


def _fingers(pattern):
    """Chain roles -> names from ``pattern(finger rig name, k)``."""
    return {f"{f}.0{k}": pattern(f, k) for f in RIG_NAMES for k in (1, 2, 3)}


_MIXAMO_FINGER = dict(zip(RIG_NAMES, ("Thumb", "Index", "Middle", "Ring", "Pinky")))
_MPFB_FINGER = dict(zip(RIG_NAMES, range(1, 6)))

PRESETS = {
    p.name: p
    for p in (
        Preset(
            "RIGIFY",
            "Rigify (generated rig)",
            {
                "hand": "DEF-hand.{s}",
                "hand_control": "hand_ik.{s}",
                "upper_arm": "ORG-upper_arm.{s}",
                "forearm": "ORG-forearm.{s}",
                **_fingers(lambda f, k: f"{f}.0{k}.{{s}}"),
                **{f"tip.{f}": f"DEF-{f}.03.{{s}}" for f in RIG_NAMES},
            },
            switch=("upper_arm_parent.{s}", "IK_FK", 0.0),
            marker="hand_ik.{s}",
        ),
        Preset(
            "METARIG",
            "Rigify metarig",
            {
                "hand": "hand.{s}",
                "upper_arm": "upper_arm.{s}",
                "forearm": "forearm.{s}",
                **_fingers(lambda f, k: f"{f}.0{k}.{{s}}"),
            },
        ),
        Preset(
            "MIXAMO",
            "Mixamo",
            {
                "hand": "mixamorig:{Side}Hand",
                "upper_arm": "mixamorig:{Side}Arm",
                "forearm": "mixamorig:{Side}ForeArm",
                **_fingers(lambda f, k: f"mixamorig:{{Side}}Hand{_MIXAMO_FINGER[f]}{k}"),
            },
        ),
        Preset(
            "MPFB",
            "MPFB2 / MakeHuman default",
            {
                "hand": "wrist.{s}",
                "upper_arm": "upperarm01.{s}",
                "forearm": "lowerarm01.{s}",
                **_fingers(lambda f, k: f"finger{_MPFB_FINGER[f]}-{k}.{{s}}"),
            },
        ),
    )
}


def _side_name(pattern, side):
    return pattern.format(s=side, Side="Right" if side == "R" else "Left")


@dataclass(frozen=True)
class BoneMap:
    """Resolved names: ``bones[(role, side)]`` for every required role and the optional
    ones present; ``switch[side]``: (bone, property, value) or absent."""

    name: str
    bones: dict
    switch: dict = field(default_factory=dict)

    def get(self, role, side, default=None):
        return self.bones.get((role, side), default)

    def bone(self, role, side) -> str:
        return self.bones[(role, side)]

    def control(self, side) -> str:
        return self.get("hand_control", side) or self.bone("hand", side)

    def tip(self, finger_rig_name, side) -> str:
        return self.get(f"tip.{finger_rig_name}", side) or self.bone(f"{finger_rig_name}.03", side)

    def has_arm(self, side) -> bool:
        return self.get("upper_arm", side) is not None and self.get("forearm", side) is not None

    def pairs(self):
        """(role.side, bone) rows, the form the UI's map stores."""
        return [(f"{role}.{side}", bone) for (role, side), bone in sorted(self.bones.items())]


def _missing_message(name, missing):
    shown = ", ".join(missing[:8]) + (f" and {len(missing) - 8} more" if len(missing) > 8 else "")
    return f"the armature {name!r} has no hand bones this add-on recognises: missing {shown}"


def from_preset(preset, bone_names, armature_name="") -> BoneMap:
    """The preset's names that ``bone_names`` has; BoneMapError naming the missing
    required bones."""
    preset = PRESETS[preset] if isinstance(preset, str) else preset
    names = set(bone_names)
    bones, missing = {}, []
    for side in SIDES:
        for role, pattern in preset.bones.items():
            bone = _side_name(pattern, side)
            if bone in names:
                bones[(role, side)] = bone
            elif role in REQUIRED_ROLES:
                missing.append(bone)
    if missing:
        raise BoneMapError(_missing_message(armature_name, missing) + f" ({preset.label} names)")
    switch = {}
    if preset.switch:
        bone, prop, value = preset.switch
        for side in SIDES:
            if _side_name(bone, side) in names:
                switch[side] = (_side_name(bone, side), prop, value)
    return BoneMap(preset.name, bones, switch)


def detect(bone_names, armature_name="") -> BoneMap:
    """The preset this armature's bones fit (a marker bone first, then the most complete);
    BoneMapError naming what is missing for the closest preset."""
    names = set(bone_names)
    scored = []
    for p in PRESETS.values():
        if p.marker and not all(_side_name(p.marker, s) in names for s in SIDES):
            continue
        found = sum(_side_name(pat, s) in names for s in SIDES for r, pat in p.bones.items() if r in REQUIRED_ROLES)
        scored.append((found, p))
    best = max(scored, key=lambda fp: fp[0])[1]
    try:
        return from_preset(best, names, armature_name)
    except BoneMapError as e:
        tried = ", ".join(p.label for p in PRESETS.values())
        raise BoneMapError(f"{e}; tried the {tried} names, or map the bones in the Bone Map panel") from None


def from_pairs(pairs, bone_names, armature_name="") -> BoneMap:
    """A map the user edited: (role.side, bone) rows; empty bones are left out."""
    names = set(bone_names)
    bones, unknown = {}, []
    for key, bone in pairs:
        role, _, side = key.rpartition(".")
        if not bone:
            continue
        if role not in ROLES or side not in SIDES:
            raise BoneMapError(f"unknown bone map role {key!r}")
        if bone not in names:
            unknown.append(bone)
        bones[(role, side)] = bone
    missing = [f"{r}.{s}" for s in SIDES for r in REQUIRED_ROLES if (r, s) not in bones]
    if unknown:
        raise BoneMapError(f"the armature {armature_name!r} has no bones named {', '.join(unknown[:8])}")
    if missing:
        raise BoneMapError(_missing_message(armature_name, missing) + " (roles of the bone map left empty)")
    return BoneMap("CUSTOM", bones)
