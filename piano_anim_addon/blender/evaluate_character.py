"""The evaluator's onset and mid-note checks on a user's character (``blender.character``):
its own pads, the tails of its tip bones (``blender.bone_map``), against the planned keys."""

import time

import bpy
import numpy as np

from ..assets import keyboard as kb
from ..assets.hand_geometry import RIG_NAMES
from .evaluate import DOWN_SHARE, TOL_XY, TOL_Z, FileReport, _against_top, _key_tables


def character_tips(char, frames):
    """The character's pads at ``frames``, in the keyboard frame: {side: (frames, 5, 3)},
    and the keys' angles (frames, 88) and hinges (88, 3) there."""
    pitches = np.arange(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1)
    g_inv = np.linalg.inv(char.placement) if char.place == "piano" else np.eye(4)
    arm, scene = char.armature, bpy.context.scene
    names = [b.name for b in arm.pose.bones]
    tips = {s: [names.index(char.bone_map.tip(f, s)) for f in RIG_NAMES] for s in ("R", "L")}
    keys = [char.load.objects.piano.keys[int(p)] for p in pitches]
    out = {s: np.zeros((len(frames), 5, 3)) for s in tips}
    angles = np.zeros((len(frames), len(keys)))
    hinges = None
    buf = np.empty(len(names) * 3, np.float32)
    for k, f in enumerate(frames):
        fi = int(np.floor(f))
        scene.frame_set(fi, subframe=float(f - fi))
        dg = bpy.context.evaluated_depsgraph_get()
        ev = arm.evaluated_get(dg)
        to_kb = g_inv @ np.array(ev.matrix_world)
        ev.pose.bones.foreach_get("tail", buf)
        t = buf.reshape(-1, 3).astype(float)
        for s, idx in tips.items():
            out[s][k] = t[idx] @ to_kb[:3, :3].T + to_kb[:3, 3]
        m = np.array([g_inv @ np.array(key.evaluated_get(dg).matrix_world) for key in keys])
        angles[k] = np.arctan2(m[:, 2, 1], m[:, 1, 1])
        hinges = m[:, :3, 3]
    return out, angles, hinges


def evaluate_character(char, record) -> FileReport:
    """The onset check of ``evaluate.evaluate_loaded`` on the character's own pads
    (``blender.character.CharacterResult``): the planned finger on its key's top face, the
    key down (``correct``, ``failures``). The same at each note's middle where its key is
    still down counts ``mid_ok``; its failures go to ``causes`` ("... (hold)")."""
    t0 = time.perf_counter()
    pitches, rects, top = _key_tables()
    notes = record["notes"]
    onsets = [n["start_frame"] for n in notes]
    middles = [(n["start_frame"] + n["end_frame"]) / 2 for n in notes]
    tips, angles, hinges = character_tips(char, onsets + middles)
    rep = FileReport(char.load.filepath, notes=len(notes))
    for k, n in enumerate(notes):
        hand, finger, p = n["hand"], int(n["finger"]), int(n["pitch"])
        ki = p - int(pitches[0])
        kinds = []
        for row, phase in ((k, ""), (k + len(notes), " (hold)")):
            if finger not in range(1, 6):
                kinds.append("no finger")
                break
            _, off, dz = _against_top(tips[hand][row, finger - 1], angles[row, ki], hinges[ki], rects[ki], top[ki])
            off, dz = float(off), float(dz)
            if not phase:
                rep.max_offkey_mm = max(rep.max_offkey_mm, off * 1e3)
                rep.max_height_mm = max(rep.max_height_mm, abs(dz) * 1e3)
            before = len(kinds)
            if angles[row, ki] < DOWN_SHARE * kb.KEY_PRESS_ANGLE:
                if not phase:
                    kinds.append("key not down")
            elif off > TOL_XY:
                kinds.append("off key" + phase)
            elif abs(dz) > TOL_Z:
                kinds.append("height" + phase)
            if phase and len(kinds) == before:
                rep.mid_ok += 1
            if kinds and len(rep.failed_notes) < 20 and not kinds[-1].startswith("no"):
                detail = f"{off * 1e3:.1f} mm off, dz {dz * 1e3:+.1f} mm"
                rep.failed_notes.append((kinds[-1], kb.pitch_name(p), hand, finger, n["start_s"], detail))
        if not [kind for kind in kinds if not kind.endswith("(hold)")]:
            rep.correct += 1
        for kind in kinds:
            store = rep.causes if kind.endswith("(hold)") else rep.failures
            store[kind] = store.get(kind, 0) + 1
    rep.seconds["checks"] = time.perf_counter() - t0
    return rep
