"""What a finger reaches from a wrist pose, by the posing model of the rig's hand
(``kinematics.HandModel``): a hand-frame point moved into a finger's workspace, how far
points are out of it, and how far the keys of a hand's notes are out of their fingers'
workspaces from a wrist. The legato arrivals (``arrival``) and the motion stage's reach
checks (held keys let go, keys the wrist waits for, free fingertip targets) share it."""

import numpy as np

from ..assets import keyboard as kb
from .kinematics import to_hand, wrist_frames


def into_workspace(model, i, hand_p, slack=0.0):
    """Hand-frame pad targets of finger index i (n, 3) moved into the finger's workspace:
    side-to-side and base-flexion angles into their limits, tip-base distance into its
    range with ``slack`` from full extension; points already inside stay where they are."""
    fi = np.full(len(hand_p), i)
    gamma, phi, d, alpha = model.base_angles(model.to_local(hand_p, fi), fi)
    gl, pl, (dlo, dhi) = model.gamma_lim[i], model.phi_lim[i], model.d_lim[i]
    g2, d2 = np.clip(gamma, *gl), np.clip(d, dlo, max(dlo, dhi - slack))
    # keep the direction from the base where only the distance is clipped (pulled
    # straight towards the base), then the base flexion into its limits
    alpha2 = model.alpha(d2, fi)
    p2 = np.clip(phi + alpha - alpha2, *pl)
    moved = (g2 != gamma) | (p2 + alpha2 != phi + alpha) | (d2 != d)
    if not moved.any():
        return hand_p
    back = model.from_local(model.local_point(g2, p2, d2, fi, alpha2), i)
    return np.where(moved[:, None], back, hand_p)


def in_workspace(model, i, hand_p, tol, slack=0.0):
    """(n,) bool: hand-frame pad targets of finger index i (n, 3) that ``into_workspace``
    moves by less than ``tol`` (metres)."""
    return np.linalg.norm(into_workspace(model, i, hand_p, slack) - hand_p, axis=1) < tol


def finger_gap(model, i, h):
    """(n,): how far (m) hand-frame pad targets ``h`` (n, 3) of finger index ``i`` are out
    of its workspace (no slack)."""
    return np.linalg.norm(into_workspace(model, i, h, slack=0.0) - h, axis=1)


def workspace_gap(model, finger, h):
    """finger_gap of targets of fingers ``finger`` (n,), 1-5."""
    out = np.zeros(len(h))
    for f in range(1, 6):
        sel = finger == f
        out[sel] = finger_gap(model, f - 1, h[sel])
    return out


def key_targets(keys, notes):
    """(len(notes), 3): where the pads of these played notes (indices into the note
    arrays of ``keys``, an ``arrival.HandKeys``) meet their keys, pressed."""
    pitch, xy = keys.note_pitch[notes], keys.note_xy[notes]
    return np.column_stack([xy, kb.key_top_z(pitch, xy[:, 1], kb.KEY_PRESS_ANGLE)])


def reach_gap(model, keys, notes, loc, rot):
    """(len(notes),): how far (m) the keys of these notes are out of their fingers'
    workspace from the wrist at ``loc`` / ``rot`` (one per note)."""
    wl, wr = wrist_frames(loc, rot, keys.side)
    return workspace_gap(model, keys.note_finger[notes], to_hand(key_targets(keys, notes), wl, wr, keys.side))


def in_reach(model, keys, notes, loc, rot, tol):
    """(len(notes),) bool: the keys of these notes within ``tol`` (metres, one or one
    per note) of their fingers' workspace from the wrist at ``loc`` / ``rot``."""
    return reach_gap(model, keys, notes, loc, rot) < tol
