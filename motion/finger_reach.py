"""Fingertip targets a finger reaches from the wrist as it is at each moment, by the
posing stage's model of the rig's hand and its workspaces (``posing.kinematics``,
``posing.reach``): free targets kept inside the finger's workspace and above the keys,
held ones slid along their key into reach, and the FK pose that puts a pad on its target
(blended in by the rig where IK influence is below 1).

A target out of reach makes Blender's IK stretch the chain towards it: the pad ends up
short of it, below it, into the keys. A target pulled into reach may in turn come out
below the key tops (the finger's workspace, from a low or turned wrist, can lie partly
inside the keys); ``reachable_above_keys`` finds a point that is both.
"""

from functools import lru_cache

import numpy as np

from ..assets import hand_geometry as hg
from ..assets import keyboard as kb
from ..assets.hand_size import HandSize
from ..posing.kinematics import hand_model, mirror_rotation, to_hand, to_world, wrist_frames
from ..posing.reach import finger_gap, in_workspace, into_workspace
from . import constants as C
from .keys import pad_floor

# Where a target pulled into reach is below the key floor, the nearest point of a grid
# over the finger's workspace (side-to-side x base flexion x tip-base distance) that is
# above it is taken.
_GRID = (7, 9, 5)


@lru_cache(maxsize=16)
def workspace_grid(size, i):
    """Hand-frame points (m, 3) spread over finger index i's workspace for a hand size
    (those the model's angles give back: a finger curled past the vertical has its pad
    behind its base, where ``HandModel.angles`` is not its inverse)."""
    model = hand_model(size)
    (g0, g1), (p0, p1), (d0, d1) = model.gamma_lim[i], model.phi_lim[i], model.d_lim[i]
    g, p, d = np.meshgrid(
        np.linspace(g0, g1, _GRID[0]),
        np.linspace(p0, p1, _GRID[1]),
        np.linspace(d0, max(d0, d1 - C.REACH_SLACK), _GRID[2]),
        indexing="ij",
    )
    pts = model.from_local(model.local_point(g.ravel(), p.ravel(), d.ravel(), np.full(g.size, i)), i)
    return pts[in_workspace(model, i, pts, 1e-6, C.REACH_SLACK)]


@lru_cache(maxsize=16)
def relaxed_slack(size: HandSize, f):
    """The reach slack of a free finger f: REACH_SLACK, or for the thumb what keeps it
    curled by THUMB_RELAXED_FLEX (the extended chain's reach less the tip-base distance
    of the coupled chain flexed that much)."""
    model = hand_model(size)
    if f != 1:
        return C.REACH_SLACK
    finger = model.geometry.finger(1)
    flex = C.THUMB_RELAXED_FLEX
    pad = hg.forward_kinematics(finger, [{}, {"x": flex}, {"x": flex * model.coupling[0]}])[-1]
    return max(C.REACH_SLACK, float(model.d_lim[0, 1] - np.linalg.norm(pad - np.asarray(finger.base))))


def reachable_above_keys(pos, f, wrist_loc, wrist_rot, side, size: HandSize):
    """Free targets of finger f (n, 3; keyboard frame) with the wrist at (n, 3) location /
    Euler rotation, moved into the finger's workspace (``relaxed_slack`` inside its reach)
    and above the keys: the target pulled into reach, raised onto the key floor if it
    came out below it; where that is out of reach again (the workspace of a low or turned
    wrist lies partly inside the keys), the nearest point of the workspace grid above the
    floor."""
    model = hand_model(size)
    i = f - 1
    slack = relaxed_slack(size, f)
    loc, r = wrist_frames(wrist_loc, wrist_rot, side)
    out = to_world(into_workspace(model, i, to_hand(pos, loc, r, side), slack), loc, r, side)
    out[:, 2] = np.maximum(out[:, 2], pad_floor(out[:, 0], out[:, 0], out[:, 1], out[:, 1]))
    h = to_hand(out, loc, r, side)
    bad = np.flatnonzero(~in_workspace(model, i, h, 1e-4, slack))
    if len(bad):
        grid = workspace_grid(size, i)  # (m, 3)
        for chunk in np.array_split(bad, max(1, len(bad) // 2000)):
            w = to_world(grid[None], loc[chunk, None, :], r[chunk, None], side)  # (k, m, 3)
            above = w[..., 2] >= pad_floor(w[..., 0], w[..., 0], w[..., 1], w[..., 1])
            dist = np.where(above, np.linalg.norm(w - pos[chunk, None, :], axis=2), np.inf)
            best = np.argmin(dist, axis=1)
            found = np.isfinite(dist[np.arange(len(chunk)), best])
            out[chunk[found]] = w[found, best[found]]
    return out


def fk_angles(pos, f, wrist_loc, wrist_rot, side, size: HandSize):
    """Euler angles (radians, the rig's XYZ channels in this hand's convention) of the
    three chain bones of finger f that put its pad on the targets ``pos`` (n, 3) with
    the wrist at (n, 3) location / rotation: ``HandModel.ik``'s coupled chain for many
    targets, clamped into the joint limits; bone name (``thumb.01`` ...) -> (n, 3)."""
    model = hand_model(size)
    i = f - 1
    fi = np.full(len(pos), i)
    loc, r = wrist_frames(wrist_loc, wrist_rot, side)
    gamma, phi, theta, _ = model.angles(model.to_local(to_hand(pos, loc, r, side), fi), fi)
    zero = np.zeros(len(pos))
    chain = (
        np.column_stack([phi, zero, gamma]),
        np.column_stack([theta, zero, zero]),
        np.column_stack([theta * model.coupling[i], zero, zero]),
    )
    # the right hand's limits (locked axes 0); the left hand's y and z are mirrored (hg.mirror_angles)
    out = {}
    for k, (joint, angles) in enumerate(zip(model.geometry.finger(f).joints, chain), start=1):
        lim = np.radians([joint.limits.get(a, (0.0, 0.0)) for a in "xyz"])  # (3, 2)
        a = np.clip(angles, lim[:, 0], lim[:, 1])
        out[f"{hg.RIG_NAMES[i]}.0{k}"] = mirror_rotation(a) if side == "L" else a
    return out


_PITCHES = np.arange(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1)
_RECTS = np.array([kb.key_top_rects(int(p)) for p in _PITCHES])  # (88, 2, 4) front, back part
_BLACK = _PITCHES[kb.is_black(_PITCHES)]
_WHITE = _PITCHES[~kb.is_black(_PITCHES)]
_BLACK_X, _WHITE_X = kb.key_centre_x(_BLACK), kb.key_centre_x(_WHITE)


def _nearest(centres, x):
    j = np.clip(np.searchsorted(centres, x), 1, len(centres) - 1)
    return np.where(np.abs(x - centres[j - 1]) <= np.abs(x - centres[j]), j - 1, j)


def key_under(x, y):
    """(n,) pitch of the key whose top is under the points (x, y) (n,): a black key where
    the point is on its top face, else the nearest white key."""
    j = _nearest(_BLACK_X, x)
    black = (np.abs(x - _BLACK_X[j]) <= kb.BLACK_KEY_WIDTH / 2) & (y >= kb.BLACK_KEY_FRONT_Y)
    return np.where(black, _BLACK[j], _WHITE[_nearest(_WHITE_X, x)])


def key_angle(pitch, y, z):
    """(n,) angle of the keys ``pitch`` whose top is at height z at y (kb.key_top_z
    inverted: z = PZ + (y - PY) tan a + h / cos a, solved for a by fixed point; h / cos a
    barely moves with a, so a few steps are exact to float precision)."""
    h = np.where(kb.is_black(pitch), kb.BLACK_KEY_HEIGHT, 0.0) - kb.KEY_PIVOT_Z
    a = np.zeros(len(z))
    for _ in range(4):
        a = np.arctan((z - kb.KEY_PIVOT_Z - h / np.cos(a)) / (y - kb.KEY_PIVOT_Y))
    return a


def _on_top(pitch, angle, xy):
    """Points at ``xy`` (n, 2) on the tops of the keys ``pitch`` turned by ``angle``."""
    return np.column_stack([xy, kb.key_top_z(pitch, xy[:, 1], angle)])


def on_key_at(pos, xy):
    """Points ``pos`` (n, 3) on the top of the key under each (pressed or part of the way)
    moved to ``xy`` (n, 2) on the same key's top at the same angle."""
    pitch = key_under(pos[:, 0], pos[:, 1])
    return _on_top(pitch, key_angle(pitch, pos[:, 1], pos[:, 2]), xy)


def reachable_on_key(pos, f, wrist_loc, wrist_rot, side, size: HandSize):
    """Held targets of finger f (n, 3; on the top of the key under each, pressed or part
    of the way) with the wrist at (n, 3) location / Euler rotation, moved along that top
    (the same part of it, white keys' front or back, HELD_EDGE inside its outline) to
    where the finger reaches it (alternating projections onto the workspace and onto the
    top), the whole way where that leaves it within HELD_SLIDE_GAP[0] of the workspace,
    none of it from HELD_SLIDE_GAP[1] on (linearly between); targets in reach stay."""
    model = hand_model(size)
    i = f - 1
    loc, r = wrist_frames(wrist_loc, wrist_rot, side)
    h = to_hand(pos, loc, r, side)
    out = finger_gap(model, i, h) > 0.0
    if not out.any():
        return pos
    p, loc, r = pos[out], loc[out], r[out]
    pitch = key_under(p[:, 0], p[:, 1])
    angle = key_angle(pitch, p[:, 1], p[:, 2])
    black = kb.is_black(pitch)
    rect = _RECTS[pitch - kb.LOWEST_PITCH, np.where(black | (p[:, 1] < kb.WHITE_KEY_NOTCH_Y), 0, 1)]
    lo, hi = rect[:, [0, 2]] + C.HELD_EDGE, rect[:, [1, 3]] - C.HELD_EDGE
    q = p.copy()
    act = np.arange(len(p))  # the targets not yet in reach
    for _ in range(C.HELD_PROJECTIONS):
        hq = to_hand(q[act], loc[act], r[act], side)
        inside = into_workspace(model, i, hq, slack=0.0)
        moves = np.linalg.norm(inside - hq, axis=1) > 0.0
        act, inside = act[moves], inside[moves]
        if not len(act):
            break
        w = to_world(inside, loc[act], r[act], side)
        q[act] = _on_top(pitch[act], angle[act], np.clip(w[:, :2], lo[act], hi[act]))
    # a slide that leaves the target out of reach anyway (the hand leaving) is not made
    hq = to_hand(q, loc, r, side)
    gap = finger_gap(model, i, hq)
    (g0, g1) = C.HELD_SLIDE_GAP
    keep = np.clip((g1 - gap) / (g1 - g0), 0.0, 1.0)[:, None]
    res = pos.copy()
    res[out] = np.where(keep > 0.0, _on_top(pitch, angle, p[:, :2] + keep * (q[:, :2] - p[:, :2])), p)
    return res
