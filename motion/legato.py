"""Keys held on from chord to chord (legato), as the wrist's path must respect them: the
keys a hand waits for before it leaves its chord (out of reach from where posing puts the
wrist at the next onset, ``posing.arrival``), how much of the wrist's compensation leaves
held keys under their fingers, and how high the palm is above the keys."""

import numpy as np

from ..assets.hand_geometry import palm_corners
from ..assets.hand_size import HandSize
from ..posing.arrival import last_chord
from ..posing.constants import PALM_CLEARANCE, REACH_MARGIN
from ..posing.kinematics import hand_model, mirror_points, mirror_rotation
from ..posing.optimise import palm_clearance
from ..posing.reach import in_reach, reach_gap
from . import constants as C
from .compensation import DEEPEST_SINK
from .posing_input import PoseArrays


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
    last = last_chord(hp)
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
    the next onset (``arrive``: posing's arrivals, KeyPose.arrival)."""
    n = len(hp.onset)
    wait = np.full(max(n - 1, 0), -np.inf)
    last = last_chord(hp)
    hold = strokes.hold_end[hp.note_stroke]
    notes = np.flatnonzero((last < n - 1) & (hold > hp.last_onset[last]))
    if not len(notes):
        return wait
    chord = last[notes]
    out = ~in_reach(hand_model(size), hp, notes, arrive[0][chord], arrive[1][chord], C.HELD_REACH_TOL)
    need = np.minimum(hold, hp.note_end - C.UNHELD_ALLOWANCE)[notes]
    np.maximum.at(wait, chord[out], need[out])
    return wait
