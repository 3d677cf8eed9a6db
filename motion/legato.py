"""Where the wrist is at a chord's onset while a key of the chord before is still held
(legato): a place from which that key stays in reach of its finger and the new chord's
keys are in reach of theirs, searched on the way between the two poses, then with the
hand shifted and turned (a grid), then continuously; the keys a hand waits for before it
leaves, and how much of the wrist's compensation leaves held keys under their fingers;
and the reach checks that these and the key releases share (the fingers' workspaces by
posing's model)."""

import numpy as np

from ..assets import keyboard as kb
from ..assets.hand_geometry import palm_corners
from ..assets.hand_size import HandSize
from ..posing.constants import PALM_CLEARANCE, REACH_MARGIN
from ..posing.kinematics import hand_model, mirror_points, mirror_rotation, to_hand, wrist_frames
from ..posing.optimise import palm_clearance
from . import constants as C
from .compensation import DEEPEST_SINK
from .finger_reach import workspace_gap
from .posing_input import PoseArrays
from .wrist_arc import pose_distance


def last_chord(hp: PoseArrays, strokes):
    """Per played note of the hand: the last of its chords the note still sounds in and
    whose pose holds it (posing poses a key held on only where the fingering holds it
    there with its finger: not a legato overlap, a key let go early or another finger's)."""
    hold = strokes.hold_end[hp.note_stroke]
    return np.clip(np.searchsorted(hp.onset, hold, side="left") - 1, hp.note_chord, hp.note_last)


def key_targets(hp: PoseArrays, notes):
    """(len(notes), 3): where the pads of these played notes (indices into hp's note
    arrays) meet their keys, pressed."""
    pitch, xy = hp.note_pitch[notes], hp.note_xy[notes]
    return np.column_stack([xy, kb.key_top_z(pitch, xy[:, 1], kb.KEY_PRESS_ANGLE)])


def reach_gap(model, hp: PoseArrays, notes, loc, rot):
    """(len(notes),): how far (m) the keys of these notes are out of their fingers'
    workspace from the wrist at ``loc`` / ``rot`` (one per note)."""
    wl, wr = wrist_frames(loc, rot, hp.side)
    return workspace_gap(model, hp.note_finger[notes], to_hand(key_targets(hp, notes), wl, wr, hp.side))


def in_reach(model, hp: PoseArrays, notes, loc, rot, tol):
    """(len(notes),) bool: the keys of these notes within ``tol`` (metres, one or one
    per note) of their fingers' workspace from the wrist at ``loc`` / ``rot``."""
    return reach_gap(model, hp, notes, loc, rot) < tol


def palm_height(hp: PoseArrays, size: HandSize):
    """The function (wrist locations, rotations (k, 3) of this hand -> (k,) m) of how far
    its palm's lowest corner is above the key tops under it (posing.optimise.palm_clearance,
    the pose problem's)."""
    corners = palm_corners(hand_model(size).geometry.scale)

    def height(loc, rot):
        if hp.side == "L":
            loc, rot = mirror_points(loc), mirror_rotation(rot)
        return palm_clearance(corners, loc, rot)

    return height


def compensation_room(hp: PoseArrays, strokes, size: HandSize):
    """(n,): per chord, the share of the wrist's compensation (COMPENSATION_SHARES, the
    largest that will do) that leaves every key down after its onset (its own, and those
    held on from before) in reach of its finger (within NEW_REACH_TOL of where it is from
    the pose) with the wrist raised by the response's height: an extended finger on a
    held key is otherwise lifted off it."""
    n = len(hp.onset)
    last = last_chord(hp, strokes)
    count = np.maximum(last - hp.note_chord + 1, 0)
    note = np.repeat(np.arange(len(count)), count)
    chord = hp.note_chord[note] + np.arange(note.size) - np.repeat(np.cumsum(count) - count, count)
    model = hand_model(size)
    loc, rot = hp.location[chord], hp.rotation[chord]
    base = reach_gap(model, hp, note, loc, rot)
    amplitude = C.COMPENSATION_AMPLITUDE * np.clip(hp.velocity, 0, 127) / 127.0  # per chord
    height = amplitude[chord]
    # a loud response sinks the wrist first: not the palm into the keys (posing keeps it
    # PALM_CLEARANCE above them, REACH_MARGIN of it room)
    sink = np.where(hp.velocity >= C.LOUD_VELOCITY, amplitude * DEEPEST_SINK, 0.0)
    palm = palm_height(hp, size)(hp.location, hp.rotation) - (PALM_CLEARANCE - REACH_MARGIN)
    room = np.zeros(n)
    for share in sorted(C.COMPENSATION_SHARES):
        up = loc + np.column_stack([np.zeros((len(chord), 2)), share * height])
        off = reach_gap(model, hp, note, up, rot) >= np.maximum(base, 0.0) + C.NEW_REACH_TOL
        fine = (share * sink <= np.maximum(palm, 0.0)) | (share == 0)
        fine[chord[off]] = False
        room[fine] = share
    return room


def keys_to_wait_for(hp: PoseArrays, strokes, size: HandSize, arrive):
    """(n - 1,): per transition, until when the wrist stays at the chord it leaves (-inf:
    no need): the latest end (less UNHELD_ALLOWANCE) of its keys held on after its last
    onset that their fingers could not reach (HELD_REACH_TOL) from where the wrist is at
    the next onset (``arrive``, legato_arrivals')."""
    n = len(hp.onset)
    wait = np.full(max(n - 1, 0), -np.inf)
    last = last_chord(hp, strokes)
    hold = strokes.hold_end[hp.note_stroke]
    notes = np.flatnonzero((last < n - 1) & (hold > hp.last_onset[last]))
    if not len(notes):
        return wait
    chord = last[notes]
    out = ~in_reach(hand_model(size), hp, notes, arrive[0][chord], arrive[1][chord], C.HELD_REACH_TOL)
    need = np.minimum(hold, hp.note_end - C.UNHELD_ALLOWANCE)[notes]
    np.maximum.at(wait, chord[out], need[out])
    return wait


def legato_arrivals(hp: PoseArrays, strokes, size: HandSize):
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
    wrist covers the rest in that chord's hold (wrist_arc.wrist_path). The paper's
    crossover does the same (4.2): the wrist moves on to the next pose after the crossed
    finger lets go and the thumb is down."""
    n = len(hp.onset)
    loc, rot = hp.location[1:].copy(), hp.rotation[1:].copy()
    last = last_chord(hp, strokes)
    hold = strokes.hold_end[hp.note_stroke]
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


def _transition_keys(hp: PoseArrays, moves, chord, held):
    """The keys to reach at the transitions ``moves``: (transition index into ``moves``,
    note, reach tolerance), the held ones (``held`` notes, left in ``chord``) first."""
    looked_at = np.isin(chord, moves)
    new = np.flatnonzero(np.isin(hp.note_chord - 1, moves))
    notes = np.concatenate([held[looked_at], new])
    tol = np.concatenate([np.full(looked_at.sum(), C.HELD_REACH_TOL), np.full(len(new), C.NEW_REACH_TOL)])
    return np.searchsorted(moves, np.concatenate([chord[looked_at], hp.note_chord[new] - 1])), notes, tol


def _mirrored(hp: PoseArrays, offsets):
    """Wrist offsets (..., 6: location, rotation) as the right hand has them, for this
    hand: a shift outwards, a roll onto the little finger's side on either hand."""
    side = -1.0 if hp.side == "L" else 1.0
    return offsets * (side, 1.0, 1.0, 1.0, side, side)


def _refined(model, hp: PoseArrays, moves, chord, held, start, bounds):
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


def _legato_places(model, hp: PoseArrays, moves, chord, held, turns):
    """``_places_on_the_way`` for transitions ``moves`` (k,), in blocks of them."""
    block = max(1, _CANDIDATES // (len(turns) * len(C.LEGATO_SHARES)))
    parts = [
        _places_on_the_way(model, hp, moves[i : i + block], chord, held, turns) for i in range(0, len(moves), block)
    ]
    return tuple(np.concatenate(p) for p in zip(*parts))


def _places_on_the_way(model, hp: PoseArrays, moves, chord, held, turns):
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
