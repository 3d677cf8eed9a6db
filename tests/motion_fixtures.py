"""Key poses for motion tests, built without the fingering and posing stages (``posed``
runs the real ones).

A deliberately simple hand: it covers five consecutive white keys and, when a chord
falls outside them, moves so the chord sits at the end it came in from (so one finger
does not play two notes in a row), plays a note with the finger over its key (fingers by rank where two
notes would share one), and lets the other fingers wait over their white keys. Enough to
exercise every motion rule; not a fingering.
"""

from dataclasses import replace

import numpy as np

from piano_anim import pipeline
from piano_anim.assets import keyboard as kb
from piano_anim.assets.hand_size import hand_size
from piano_anim.fingering.model import FingeredChord
from piano_anim.motion import constants as C
from piano_anim.posing.arrival import with_arrivals
from piano_anim.posing.model import HandPoses, KeyPose, MotionCost, PosePlan, WristPose
from piano_anim.score.chords import group_chords
from piano_anim.score.model import Note, Performance

WHITE = [p for p in range(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1) if not kb.is_black(p)]
_WHITE_INDEX = {p: i for i, p in enumerate(WHITE)}
WHITE_Y, BLACK_Y = 0.030, 0.080  # contact points along the key
WAIT_HEIGHT = 0.010  # waiting fingertips above the white key tops


def white_index(pitch):
    return _WHITE_INDEX[pitch] if pitch in _WHITE_INDEX else _WHITE_INDEX[pitch - 1] + 0.5


def contact(pitch):
    y = BLACK_Y if kb.is_black(pitch) else WHITE_Y
    return (float(kb.key_centre_x(pitch)), y, float(kb.key_top_z(pitch, y, kb.KEY_PRESS_ANGLE)))


def _fingers(ws, anchor, side):
    """Fingers for white-key positions ``ws`` (ascending) with the hand at ``anchor``."""
    rel = np.asarray(ws) - anchor
    f = np.floor(rel + 0.5).astype(int) + 1 if side == "R" else 5 - np.floor(rel + 0.5).astype(int)
    if len(set(f)) == len(f) and f.min() >= 1 and f.max() <= 5:
        return [int(x) for x in f]
    spread = np.round(np.linspace(1, 5, len(ws))).astype(int) if len(ws) > 1 else np.array([3])
    return [int(x) for x in (spread if side == "R" else spread[::-1])]


def key_poses(performance: Performance, side: str) -> list[KeyPose]:
    out, anchor, sounding = [], None, []  # sounding: (note, finger) still held
    for chord in performance.chords.get(side, ()):
        notes = list(chord.notes)
        if len(notes) > 5:  # a hand plays five notes at most: keep the outer ones
            notes = notes[:2] + notes[-3:]
        ws = [white_index(n.pitch) for n in notes]
        lo, hi = min(ws), max(ws)
        if anchor is None:
            anchor = int(lo)
        if lo < anchor and hi - lo <= 4:  # shift down: the chord's top at the hand's top
            anchor = int(np.ceil(hi - 4))
        elif hi > anchor + 4 or hi - lo > 4:  # shift up: the chord's bottom at the hand's bottom
            anchor = int(np.floor(lo))
        anchor = int(np.clip(anchor, 0, len(WHITE) - 5))
        fingers = _fingers(ws, anchor, side)
        sounding = [(n, f) for n, f in sounding if n.end > chord.start and f not in fingers]
        tips = {}
        for f in range(1, 6):
            home = WHITE[anchor + (f - 1 if side == "R" else 5 - f)]
            tips[f] = (float(kb.key_centre_x(home)), WHITE_Y, WAIT_HEIGHT)
        for n, f in sounding + list(zip(notes, fingers)):
            tips[f] = contact(n.pitch)
        instructed = tuple(f in fingers or f in {g for _, g in sounding} for f in range(1, 6))
        fc = FingeredChord(
            chord=chord.__class__(chord.hand, tuple(notes), chord.roll),
            fingers=tuple(fingers),
            finger_x=tuple(tips[f][0] for f in range(1, 6)),
            cost=0.0,
            held=tuple(sounding),
        )
        xs = [tips[f][0] for f in range(1, 6)]
        wrist = WristPose((float(np.mean(xs)), -0.11, 0.07), (0.0, 0.0, 0.0))
        out.append(KeyPose(fc, wrist, tuple(tips[f] for f in range(1, 6)), instructed))
        sounding += list(zip(notes, fingers))
    return out


def pose_plan(performance: Performance, hands=None) -> PosePlan:
    """A PosePlan of the medium hand for ``performance``: ``hands`` (side -> KeyPoses in
    time order; default: this module's key poses of both hands) as its optimised poses,
    with their legato arrivals as posing gives them."""
    if hands is None:
        hands = {side: key_poses(performance, side) for side in ("R", "L")}
    cost = MotionCost(0.0, 0.0, 0.0)
    poses = {side: HandPoses(side, tuple(kps), tuple(kps), cost, cost) for side, kps in hands.items()}
    return with_arrivals(PosePlan(poses, hand_size("M"), performance))


def posed(performance: Performance) -> PosePlan:
    """The key poses of the real fingering and posing stages (medium hand)."""
    return pipeline.run_performance(performance, until="poses").poses


def with_poses(plan: PosePlan, side, poses) -> PosePlan:
    """``plan`` with the optimised key poses of hand ``side`` replaced by ``poses`` (their
    legato arrivals found again)."""
    return with_arrivals(replace(plan, hands={**plan.hands, side: replace(plan.hands[side], optimised=tuple(poses))}))


def at_poses(plan: PosePlan) -> PosePlan:
    """``plan`` with no legato arrival: the wrist at every pose at its onset."""
    hands = {
        s: replace(h, optimised=tuple(replace(kp, arrival=None) for kp in h.optimised)) for s, h in plan.hands.items()
    }
    return replace(plan, hands=hands)


def performance_from(notes_rl, pedals=()):
    """A Performance from (pitch, start, end, velocity, hand) tuples."""
    notes = tuple(sorted((Note(p, s, e, v, h, 0, 0) for p, s, e, v, h in notes_rl), key=lambda n: (n.start, n.pitch)))
    chords = {h: tuple(group_chords(notes, h)) for h in ("R", "L")}
    return Performance(notes, chords, tuple(pedals), (), ())


# --- Independent checks of motion curves against the key geometry ----------------------


def key_surface_z(pitch, angle, y):
    """Top of key ``pitch`` turned by ``angle`` about its pivot line, at distance y."""
    top = np.where(kb.is_black(pitch), kb.BLACK_KEY_HEIGHT, 0.0)
    s, c = np.sin(angle), np.cos(angle)
    qy = kb.KEY_PIVOT_Y - s * (top - kb.KEY_PIVOT_Z)  # the pivot-to-top point, rotated
    qz = kb.KEY_PIVOT_Z + c * (top - kb.KEY_PIVOT_Z)
    return qz + s / c * (y - qy)


def key_under(x, y):
    """Pitch of the key top under (x, y) (-1 where there is none), brute force."""
    pitches = np.arange(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1)
    cx = kb.key_centre_x(pitches)
    black = kb.is_black(pitches)
    half = np.where(black, kb.BLACK_KEY_WIDTH, kb.WHITE_KEY_WIDTH) / 2
    inside = np.abs(x[:, None] - cx[None, :]) <= half[None, :]
    on_black = inside & black[None, :] & (y[:, None] >= kb.BLACK_KEY_FRONT_Y)
    on_white = inside & ~black[None, :] & ~on_black.any(axis=1, keepdims=True)
    hit = on_black | on_white
    hit &= ((y >= 0) & (y <= kb.WHITE_KEY_LENGTH))[:, None]
    return np.where(hit.any(axis=1), pitches[hit.argmax(axis=1)], -1)


def angle_at(motion, pitch, t):
    c = motion.keys.get(int(pitch))
    return 0.0 if c is None else np.interp(t, c.times, c.values)


def fingered_notes(plan: PosePlan):
    for side, poses in plan.hands.items():
        for kp in poses.optimised:
            for note, finger in zip(kp.notes, kp.fingers):
                yield side, note, finger


def onsets_off(motion, plan):
    """Fingered notes whose key is not fully down at the onset, or whose planned finger's
    target is not on that key's pressed top then."""
    off = []
    for side, note, finger in fingered_notes(plan):
        a = angle_at(motion, note.pitch, note.start)
        tip = motion.hands[side].fingertip_targets[finger]
        x, y, z = (np.interp(note.start, tip.times, tip.values[:, d]) for d in range(3))
        if (
            abs(a - kb.KEY_PRESS_ANGLE) > 1e-12
            or key_under(np.array([x]), np.array([y]))[0] != note.pitch
            or abs(z - key_surface_z(note.pitch, a, y)) > 1e-6
        ):
            off.append((side, note, finger))
    return off


def holds_off(motion, plan):
    """Fingered notes whose finger leaves the pressed key before the key starts rising."""
    off = []
    for side, note, finger in fingered_notes(plan):
        key = motion.keys[note.pitch]
        hold_end = key.times[np.searchsorted(key.times, note.start) + 1]  # the key starts rising
        tip = motion.hands[side].fingertip_targets[finger]
        ts = np.linspace(note.start, hold_end, 5)
        y = np.interp(ts, tip.times, tip.values[:, 1])
        z = np.interp(ts, tip.times, tip.values[:, 2])
        if not np.allclose(z, key_surface_z(note.pitch, kb.KEY_PRESS_ANGLE, y), atol=1e-6):
            off.append((side, note, finger))
    return off


def deepest_below_keys(motion, step=0.008):
    """Largest depth (m) of any fingertip target below the current top of the key under
    it, sampled every ``step`` seconds and at every key."""
    worst = 0.0
    for _side, hand in motion.hands.items():
        for _finger, tip in hand.fingertip_targets.items():
            t = np.union1d(np.arange(tip.times[0], tip.times[-1], step), tip.times)
            x, y, z = (np.interp(t, tip.times, tip.values[:, d]) for d in range(3))
            pitch = key_under(x, y)
            on = pitch >= 0
            ang = np.array([angle_at(motion, p, tt) for p, tt in zip(pitch[on], t[on])])
            if on.any():
                worst = max(worst, float(np.max(key_surface_z(pitch[on], ang, y[on]) - z[on])))
    return worst


def strokes_off(motion, plan, samples=4):
    """Fingered notes whose finger's target is not on its key at some instant from the
    strike (the key starts down) to the top of its rise, or whose target is keyed at
    times the key is not inside that stroke, except in the hold, where the key is still
    (elsewhere sub-frames would disagree); the key's keys of a stroke: strike, its ease
    keys, onset, hold end, up (motion.keys)."""
    ease = len(C.STRIKE_EASE_AT)
    off = []
    for side, note, finger in fingered_notes(plan):
        key = motion.keys[note.pitch]
        i = int(np.searchsorted(key.times, note.start - 1e-9))
        own = key.times[i - 1 - ease : i + 3]
        tip = motion.hands[side].fingertip_targets[finger]
        inner = tip.times[(tip.times > own[0] + 1e-9) & (tip.times < own[-1] - 1e-9)]
        inner = inner[(inner < key.times[i] - 1e-9) | (inner > key.times[i + 1] + 1e-9)]
        t = np.union1d(own, np.linspace(own[0], own[-1], samples * len(own)))
        x, y, z = (np.interp(t, tip.times, tip.values[:, d]) for d in range(3))
        a = np.interp(t, key.times, key.values)
        if (
            not np.isin(np.round(inner, 9), np.round(own, 9)).all()
            or (key_under(x, y) != note.pitch).any()
            or not np.allclose(z, key_surface_z(note.pitch, a, y), atol=1e-4)
        ):
            off.append((side, note, finger))
    return off
