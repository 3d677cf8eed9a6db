"""Where the wrist is at a chord's onset while a key of the chord before is still held
(legato): the posing stage's last part. A place from which that key stays in reach of
its finger and the new chord's keys are in reach of theirs, searched on the way between
the two poses, then with the hand shifted and turned (a grid), then continuously
(Levenberg-Marquardt near either pose). ``with_arrivals`` gives each optimised KeyPose of
a PosePlan its ``arrival``; the motion stage moves the wrist through the poses and their
arrivals and solves no wrist place of its own."""

from dataclasses import dataclass, replace

import numpy as np

from ..assets import keyboard as kb
from ..assets.hand_size import HandSize
from ..score.model import Note
from . import constants as C
from .kinematics import hand_model, to_hand, wrist_frames
from .model import PosePlan, WristPose
from .reach import in_reach, key_targets, workspace_gap

_EDGE = 0.002  # contact points are kept this far inside a key's top


@dataclass(frozen=True)
class HandKeys:
    """The key poses of one hand in time order as arrays, with the keys they play."""

    side: str
    onset: np.ndarray  # (n,) chord onsets (first note)
    location: np.ndarray  # (n, 3) wrist
    rotation: np.ndarray  # (n, 3)
    notes: tuple  # per played note (in chord order): its score.model.Note
    note_chord: np.ndarray  # per played note: chord index
    note_last: np.ndarray  # the last chord whose pose holds it with its finger (FingeredChord.held)
    note_finger: np.ndarray  # finger 1..5
    note_pitch: np.ndarray
    note_end: np.ndarray  # the note's end (s)
    note_hold: np.ndarray  # when its key starts rising (s)
    note_xy: np.ndarray  # (m, 2) contact point on the key top


def _on_key(pitch, x, y):
    """Clamp a contact point into the key's top: a white key's front part, or its narrow
    back part between the black keys where posing put it there (fingertips'
    ``between_black``)."""
    c = kb.key_centre_x(pitch)
    black = kb.is_black(pitch)
    back = ~black & (y >= kb.WHITE_KEY_NOTCH_Y)
    half = np.where(black, kb.BLACK_KEY_WIDTH, kb.WHITE_KEY_WIDTH - kb.WHITE_KEY_GAP) / 2 - _EDGE
    narrow = kb.white_key_back_spans(pitch)
    x_lo = np.where(back, narrow[:, 0] + _EDGE, c - half)
    x_hi = np.where(back, narrow[:, 1] - _EDGE, c + half)
    y_lo = np.where(black, kb.BLACK_KEY_FRONT_Y + _EDGE, np.where(back, kb.WHITE_KEY_NOTCH_Y + _EDGE, _EDGE))
    y_hi = np.where(black | back, kb.WHITE_KEY_LENGTH - _EDGE, kb.WHITE_KEY_NOTCH_Y - _EDGE)
    return np.column_stack([np.clip(x, x_lo, x_hi), np.clip(y, y_lo, y_hi)])


def hand_keys(side, poses, hold) -> HandKeys:
    """``poses``: KeyPoses of hand ``side`` in time order; ``hold``: each note they play ->
    when its key starts rising (s)."""
    n = len(poses)
    notes: list = []
    chord_list: list[int] = []
    finger_list: list[int] = []
    xy_list: list = []
    index: dict = {}  # (note, finger) -> its row
    last_list: list[int] = []
    for i, kp in enumerate(poses):
        for note, finger in kp.source.held:
            j = index.get((note, finger))
            if j is not None:
                last_list[j] = i
        for note, finger in zip(kp.notes, kp.fingers):
            index[(note, finger)] = len(notes)
            last_list.append(i)
            notes.append(note)
            chord_list.append(i)
            finger_list.append(finger)
            xy_list.append(kp.fingertips[finger - 1][:2])
    chord_of = np.array(chord_list, np.int64)
    pitch = np.array([note.pitch for note in notes], np.int64)
    start = np.array([note.start for note in notes], float)
    xy = np.array(xy_list, float).reshape(-1, 2)
    first = np.searchsorted(chord_of, np.arange(n))
    return HandKeys(
        side=side,
        onset=np.minimum.reduceat(start, first) if len(start) else np.zeros(n),
        location=np.array([kp.wrist.position for kp in poses], float).reshape(n, 3),
        rotation=np.array([kp.wrist.rotation for kp in poses], float).reshape(n, 3),
        notes=tuple(notes),
        note_chord=chord_of,
        note_last=np.array(last_list, np.int64),
        note_finger=np.array(finger_list, np.int64),
        note_pitch=pitch,
        note_end=np.array([note.end for note in notes], float),
        note_hold=np.array([hold[note] for note in notes], float),
        note_xy=_on_key(pitch, xy[:, 0], xy[:, 1]),
    )


def own_hold_end(start, end):
    """When a key played from ``start`` to ``end`` (s; floats or arrays) starts rising of
    itself: half its release before the note's end (half way up as the note ends), no
    sooner than MIN_HOLD_TIME after its onset. The motion stage's key strokes start from
    it (motion.timing.key_timing)."""
    return np.maximum(end - 0.5 * C.RELEASE_TIME, start + C.MIN_HOLD_TIME)


def key_rises(notes) -> dict[Note, float]:
    """Per note (score.model.Note): when its key starts rising, as the score times it
    (``own_hold_end``: the motion stage's key timing before any finger must leave; a key
    struck again there rises up to 20 ms sooner)."""
    return {n: float(own_hold_end(n.start, n.end)) for n in notes}


def with_arrivals(plan: PosePlan) -> PosePlan:
    """``plan`` with every optimised KeyPose's ``arrival`` (legato_arrivals, from the
    notes' key_rises); None where the wrist is at its pose at the onset."""
    rises = key_rises(plan.performance.notes)
    hands = {}
    for side, hp in plan.hands.items():
        order = sorted(range(len(hp.optimised)), key=lambda i: hp.optimised[i].time)
        keys = hand_keys(side, [hp.optimised[i] for i in order], rises)
        arrival: list[WristPose | None] = [None] * len(order)
        if len(order) > 1:
            loc, rot = legato_arrivals(keys, plan.hand_size)
            moved = np.any(loc != keys.location[1:], axis=1) | np.any(rot != keys.rotation[1:], axis=1)
            for k in np.flatnonzero(moved):
                (x, y, z), (rx, ry, rz) = loc[k].tolist(), rot[k].tolist()
                arrival[order[k + 1]] = WristPose((x, y, z), (rx, ry, rz))
        poses = tuple(replace(kp, arrival=a) for kp, a in zip(hp.optimised, arrival))
        hands[side] = replace(hp, optimised=poses)
    return replace(plan, hands=hands)


def last_chord(hp: HandKeys):
    """Per played note of the hand: the last of its chords the note still sounds in and
    whose pose holds it (posing poses a key held on only where the fingering holds it
    there with its finger: not a legato overlap, a key let go early or another finger's)."""
    return np.clip(np.searchsorted(hp.onset, hp.note_hold, side="left") - 1, hp.note_chord, hp.note_last)


def pose_distance(loc, rot, to_loc, to_rot):
    """How far (m) a wrist is from a pose: its way there plus the swing of the pads by
    the turn (HAND_REACH per radian)."""
    return np.linalg.norm(to_loc - loc, axis=-1) + C.HAND_REACH * np.abs(to_rot - rot).sum(-1)


def legato_arrivals(hp: HandKeys, size: HandSize):
    """Where the wrist is at each chord's onset from the second on: (location, rotation),
    (n - 1, 3) each. At its pose unless a key of the chord it leaves is held into that
    onset (legato) and its finger cannot reach it from the pose: then the place nearest
    the pose (by ``pose_distance``) from which the held keys stay in reach
    (HELD_REACH_TOL) and the next chord's keys are in reach too. Looked for on the way
    between the two poses (LEGATO_SHARES); where no place on it will do, on the way with
    the hand shifted, raised or lowered, turned and rolled (LEGATO_TURNS), as a pianist
    turns the hand to pass the thumb under or a finger over it; where none of those will
    do either, near the next pose in all six coordinates (``_refined``), then near the
    pose it leaves (the hand stays while the new finger reaches, then follows). The
    wrist covers the rest in that chord's hold (motion.wrist_arc.wrist_path). The paper's
    crossover does the same (4.2): the wrist moves on to the next pose after the crossed
    finger lets go and the thumb is down."""
    n = len(hp.onset)
    loc, rot = hp.location[1:].copy(), hp.rotation[1:].copy()
    last, hold = last_chord(hp), hp.note_hold
    held = np.flatnonzero((last < n - 1) & (hold >= hp.onset[np.minimum(last + 1, n - 1)] - C.LEGATO_OVERLAP))
    if not len(held):
        return loc, rot
    model = hand_model(size)
    chord = last[held]
    # the held keys from the next pose: those out of reach say which transitions to look at
    out = ~in_reach(model, hp, held, hp.location[chord + 1], hp.rotation[chord + 1], C.HELD_REACH_TOL)
    moves = np.unique(chord[out])
    if not len(moves):
        return loc, rot
    found, at_loc, at_rot, short = _legato_places(model, hp, moves, chord, held, np.zeros((1, 6)))
    loc[moves[found]], rot[moves[found]] = at_loc[found], at_rot[found]
    # turns reach only keys the way misses by little
    moves = moves[~found & (short < C.LEGATO_TURN_REACH)]
    if len(moves):
        found, at_loc, at_rot, _ = _legato_places(model, hp, moves, chord, held, _LEGATO_TURNS)
        loc[moves[found]], rot[moves[found]] = at_loc[found], at_rot[found]
        moves = moves[~found]
    # then near the next pose, and near the pose it leaves (the hand stays, the new
    # finger reaches for its key)
    for start, bounds in ((1, C.LEGATO_REFINE), (0, C.LEGATO_REFINE_LEAVING)):
        if len(moves):
            found, at_loc, at_rot = _refined(model, hp, moves, chord, held, start, bounds)
            loc[moves[found]], rot[moves[found]] = at_loc[found], at_rot[found]
            moves = moves[~found]
    return loc, rot


def _transition_keys(hp: HandKeys, moves, chord, held):
    """The keys to reach at the transitions ``moves``: (transition index into ``moves``,
    note, reach tolerance), the held ones (``held`` notes, left in ``chord``) first."""
    looked_at = np.isin(chord, moves)
    new = np.flatnonzero(np.isin(hp.note_chord - 1, moves))
    notes = np.concatenate([held[looked_at], new])
    tol = np.concatenate([np.full(looked_at.sum(), C.HELD_REACH_TOL), np.full(len(new), C.NEW_REACH_TOL)])
    return np.searchsorted(moves, np.concatenate([chord[looked_at], hp.note_chord[new] - 1])), notes, tol


def _mirrored(hp: HandKeys, offsets):
    """Wrist offsets (..., 6: location, rotation) as the right hand has them, for this
    hand: a shift outwards, a roll onto the little finger's side on either hand."""
    side = -1.0 if hp.side == "L" else 1.0
    return offsets * (side, 1.0, 1.0, 1.0, side, side)


def _refined(model, hp: HandKeys, moves, chord, held, start, bounds):
    """For transitions ``moves`` that neither the way nor the grid of turns serves: a
    wrist within ``bounds`` (as LEGATO_REFINE) of the next pose (``start`` 1) or of the
    one it leaves (0) that reaches every key, by Levenberg-Marquardt on its six
    coordinates from that pose (residuals: how far each
    key is out of its finger's workspace beyond its aim, the new chord's keys inside it,
    as one reached at the edge of its tolerance left a pad 1 mm above its key;
    LEGATO_REFINE_STEPS steps, all transitions at once): (found (k,) bool, location
    (k, 3), rotation (k, 3))."""
    row, notes, tol = _transition_keys(hp, moves, chord, held)
    targets, fingers = key_targets(hp, notes), hp.note_finger[notes]
    k = len(moves)
    order = np.argsort(row, kind="stable")
    count = np.bincount(row, minlength=k)
    slot = np.empty(len(row), np.int64)
    slot[order] = np.arange(len(row)) - np.repeat(np.cumsum(count) - count, count)
    lo, hi = np.array(bounds).T
    lo, hi = np.concatenate([lo[:3], np.radians(lo[3:])]), np.concatenate([hi[:3], np.radians(hi[3:])])
    pose = np.hstack([hp.location[moves + start], hp.rotation[moves + start]])
    # one unit of each coordinate in metres of pad travel (HAND_REACH per radian)
    unit = np.array([1.0, 1.0, 1.0, C.HAND_REACH, C.HAND_REACH, C.HAND_REACH])

    aim = np.where(tol == C.NEW_REACH_TOL, 0.0, tol / 2)  # the new chord's keys inside, the held within half

    def gaps(offset):  # offsets (j, k, 6) -> how far each key is out of reach (j, keys)
        at = (pose + _mirrored(hp, offset))[:, row]
        wl, wr = wrist_frames(at[..., :3].reshape(-1, 3), at[..., 3:].reshape(-1, 3), hp.side)
        h = to_hand(np.tile(targets, (len(offset), 1)), wl, wr, hp.side)
        return workspace_gap(model, np.tile(fingers, len(offset)), h).reshape(len(offset), -1)

    def residuals(gap):  # (j, keys) -> (j, k, most keys of a transition)
        res = np.zeros((len(gap), k, count.max()))
        res[:, row, slot] = np.maximum(gap - aim, 0.0)
        return res

    offset, damping = np.zeros((k, 6)), np.full(k, 1e-3)
    gap = gaps(offset[None])[0]
    res = residuals(gap[None])[0]
    step = 1e-4 / unit
    for _ in range(C.LEGATO_REFINE_STEPS):
        # the six forward differences in one go
        nudged = residuals(gaps(offset[None] + (step[:, None] * np.eye(6))[:, None, :]))
        jac = np.moveaxis((nudged - res) / step[:, None, None], 0, -1)
        lhs = np.einsum("kri,krj->kij", jac, jac) + damping[:, None, None] * np.diag(unit**2)
        trial = np.clip(offset - np.linalg.solve(lhs, np.einsum("kri,kr->ki", jac, res)[..., None])[..., 0], lo, hi)
        gap_t = gaps(trial[None])[0]
        res_t = residuals(gap_t[None])[0]
        better = (res_t**2).sum(1) < (res**2).sum(1)
        offset[better], res[better] = trial[better], res_t[better]
        gap = np.where(better[row], gap_t, gap)
        # (floored: lost against J^T J after many good steps, it left the equations of a
        # rank-deficient Jacobian singular)
        damping = np.where(better, np.maximum(damping / 3, 1e-9), damping * 4)
    worst = np.full(k, -np.inf)  # the farthest key of each transition, beyond its tolerance
    np.maximum.at(worst, row, gap - tol)
    at = pose + _mirrored(hp, offset)
    return worst < 0, at[:, :3], at[:, 3:]


# LEGATO_TURNS as (n, 6) offsets of the wrist: location (m), rotation (radians)
_LEGATO_TURNS = np.array(
    [
        (dx, 0.0, dz, 0.0, roll, yaw)
        for dx in C.LEGATO_TURNS["shift"]
        for dz in C.LEGATO_TURNS["raise"]
        for yaw in np.radians(C.LEGATO_TURNS["yaw"])
        for roll in np.radians(C.LEGATO_TURNS["roll"])
    ]
)


_CANDIDATES = 100_000  # wrist places looked at in one go (memory: a few arrays of them per key)


def _legato_places(model, hp: HandKeys, moves, chord, held, turns):
    """``_places_on_the_way`` for transitions ``moves`` (k,), in blocks of them."""
    block = max(1, _CANDIDATES // (len(turns) * len(C.LEGATO_SHARES)))
    parts = [
        _places_on_the_way(model, hp, moves[i : i + block], chord, held, turns) for i in range(0, len(moves), block)
    ]
    return tuple(np.concatenate(p) for p in zip(*parts))


def _places_on_the_way(model, hp: HandKeys, moves, chord, held, turns):
    """For transitions ``moves`` (indices of the chords they leave): whether some wrist on
    the way (LEGATO_SHARES of it, each with every offset of ``turns``) reaches their held
    keys (``held`` notes, left in ``chord``) and the next chord's keys, and the one
    nearest the next pose: (found (k,) bool, location (k, 3), rotation (k, 3), and how
    far (m) beyond its tolerance the farthest key is from the wrist nearest to
    reaching them all (k,))."""
    row, notes, tol = _transition_keys(hp, moves, chord, held)
    s = np.asarray(C.LEGATO_SHARES)
    # candidates per transition: every share with every offset
    cs, co = np.repeat(s, len(turns)), np.tile(turns, (len(s), 1))
    m = len(cs)
    a, b = hp.location[moves], hp.location[moves + 1]
    ra, rb = hp.rotation[moves], hp.rotation[moves + 1]
    co = _mirrored(hp, co)
    cand_loc = a[:, None] + cs[None, :, None] * (b - a)[:, None] + co[None, :, :3]
    cand_rot = ra[:, None] + cs[None, :, None] * (rb - ra)[:, None] + co[None, :, 3:]
    # every key from every candidate of its transition (the frames once per candidate)
    wl, wr = wrist_frames(cand_loc.reshape(-1, 3), cand_rot.reshape(-1, 3), hp.side)
    frame = (row[:, None] * m + np.arange(m)).ravel()
    pads = to_hand(np.repeat(key_targets(hp, notes), m, axis=0), wl[frame], wr[frame], hp.side)
    gap = workspace_gap(model, np.repeat(hp.note_finger[notes], m), pads).reshape(len(row), m)
    worst = np.full((len(moves), m), -np.inf)  # per candidate: its farthest key, beyond its tolerance
    np.maximum.at(worst, row, gap - tol[:, None])
    all_fine = worst < 0
    cost = np.where(all_fine, pose_distance(cand_loc, cand_rot, b[:, None], rb[:, None]), np.inf)
    best = np.argmin(cost, axis=1)
    k = np.arange(len(moves))
    return all_fine[k, best], cand_loc[k, best], cand_rot[k, best], worst.min(1)
