"""IK target paths of the five fingertips of one hand, and their IK influence.

Per finger, a stroke is: approach (from APPROACH_LIFT above the contact point down to the
key top), strike (with the key, to the pressed surface at the onset), hold (on the pressed
surface), release (up with the key) and lift-off. In between, the fingertip moves with a
minimum-jerk profile to the places the fingering stage gave it for the chords it does not
play (KeyPose.fingertips) and waits there, dipping with the strikes of its neighbours
(finger_dependence). Moving and waiting fingertips keep HOVER_CLEARANCE above every key
top they pass over; waiting places keep their side of their neighbours (the fingering
stage, free_fingers.in_finger_order) and a moving fingertip that comes closer than
MIN_FINGERTIP_GAP to one passes over it. Free fingertips then keep MIN_MOVING_GAP across
x from their neighbours at every key (a free thumb beside the index, but not where the
hand crosses over or under; _spaced_free_moves), and free targets are kept inside the
finger's reach from the wrist as it is at each moment, above the keys and clear of the
other hand's fingertips (_within_reach, finger_reach, hands_apart), so IK seldom
stretches a pad into the keys (approach and lift-off keys beside a stroke are left as
they are; where those are out of reach, the free targets next to them are eased from
their places into reach, _stretch_eased). Last, the fingertips of a hand are kept
PAD_GAP apart in 3D, as targets and then where the fingers reach them, wherever the pull
into reach or the easing brought two together (_pads_apart); the FK pose blended in
between strokes reaches the same targets.
"""

from dataclasses import dataclass

import numpy as np

from ..assets import keyboard as kb
from ..fingering.free_fingers import in_finger_order
from ..posing.kinematics import hand_model, to_hand, to_world, wrist_frames
from . import constants as C
from .finger_dependence import Y_MAX, dependence, sympathy_offsets
from .finger_reach import (
    fk_angles,
    into_workspace,
    key_under,
    on_key_at,
    reachable_above_keys,
    reachable_on_key,
    relaxed_slack,
)
from .hands_apart import clear_of, near_times, over
from .keys import pad_floor
from .legato import in_reach
from .model import LINEAR, Curve, gradual, interp_rows
from .posing_input import PoseArrays
from .reaching import minimum_jerk, window_samples
from .timing import KeyStrokes, strike_keys
from .wrist_arc import WristPath, dedupe, transition_segments

CONTACT, HOVER, WAIT = 0, 1, 2  # kinds of anchor keys


@dataclass(frozen=True)
class FingerPath:
    times: np.ndarray  # (n,)
    pos: np.ndarray  # (n, 3) IK target
    kind: np.ndarray  # (n,) CONTACT, HOVER or WAIT
    influence: Curve  # (m,)
    dropped: int  # strokes this finger could not play (planned while it held another key)
    fk: dict | None = None  # chain bone -> (k, 3) Euler radians at ``fk_times``: the pose that reaches ``pos``
    fk_times: np.ndarray | None = None  # (k,) the times where FK is blended in (IK influence < 1)


def _finger_strokes(poses: PoseArrays, f, strokes: KeyStrokes):
    """Strokes finger f can play, in time order: (rows of strokes, pitch, contact x y),
    and how many it cannot: a stroke planned while the finger is still down on its
    previous key (a fingering error) is dropped."""
    sel = poses.note_finger == f
    rows = poses.note_stroke[sel]
    order = np.argsort(strokes.onset[rows], kind="stable")
    rows, pitch, xy = rows[order], poses.note_pitch[sel][order], poses.note_xy[sel][order]
    keep = np.ones(len(rows), bool)
    last = -np.inf
    for k, r in enumerate(rows):
        if strokes.strike[r] <= last + C.MIN_HOLD_TIME:
            keep[k] = False
        else:
            last = strokes.onset[r]
    return rows[keep], pitch[keep], xy[keep], int((~keep).sum())


def _rides(strokes: KeyStrokes, rows):
    """(len(rows) - 1,) bool: a finger's next stroke (of its strokes ``rows``) strikes the
    same key again from part-way up (timing: REPEAT_RISE), so it rides the key up and
    pushes it down again without letting go."""
    r0, r1 = rows[:-1], rows[1:]
    return (r1 == r0 + 1) & (strokes.pitch[r1] == strokes.pitch[r0]) & (strokes.rise[r0] < 1.0)


def legato_limits(poses: PoseArrays, strokes: KeyStrokes):
    """(rows, latest key-up time): a finger must be off its key MIN_FREE_TIME before it
    starts its next stroke (unless it strikes the same key again from part-way up), and
    before another finger (or hand) strikes its key again, so a key it would still hold
    rises early, with the finger."""
    rows, latest = [], []
    for f in range(1, 6):
        r = _finger_strokes(poses, f, strokes)[0]
        lets_go = ~_rides(strokes, r)
        rows.append(r[:-1][lets_go])
        latest.append(strokes.strike[r[1:]][lets_go] - C.MIN_FREE_TIME)
        # the key's next stroke is not this finger's next one
        again = r[r < len(strokes) - 1]
        again = again[(strokes.pitch[again + 1] == strokes.pitch[again]) & ~np.isin(again + 1, r)]
        rows.append(again)
        latest.append(strokes.strike[again + 1] - C.MIN_FREE_TIME)
    # one limit a key, the soonest
    rows_all = np.concatenate(rows)
    soonest = np.full(len(strokes), np.inf)
    np.minimum.at(soonest, rows_all, np.concatenate(latest))
    keep = np.unique(rows_all)
    return keep, soonest[keep]


def _out_of_reach_along(poses: PoseArrays, start, end, samples, wrist: WristPath, model, tol):
    """(t, out), (len(start), samples) each: ``samples`` instants from ``start`` to
    ``end`` of each of the hand's notes, and whether its key is then out of its finger's
    reach (``tol``) from the wrist (``model``: posing's hand model)."""
    t = start[:, None] + np.linspace(0.0, 1.0, samples) * (end - start)[:, None]
    loc, rot = (interp_rows(t.ravel(), wrist.times, v) for v in (wrist.location, wrist.rotation))
    notes = np.repeat(np.arange(len(start)), samples)
    return t, ~in_reach(model, poses, notes, loc, rot, tol).reshape(t.shape)


def ride_limits(poses: PoseArrays, strokes: KeyStrokes, wrist: WristPath, model):
    """(rows, latest key-up time): a finger rides its key all the way up, so where its hand
    moves on while the key rises (a leap leaves as the keys start rising), the key is up
    by the last of RIDE_SAMPLES instants of its rise at which the key is still in its
    finger's reach from the wrist (``model``: posing's hand model, HELD_REACH_TOL, as
    held keys are): the finger rides it up faster rather than being dragged off it by
    IK. A key out of reach as it starts rising is left as it is."""
    rows = poses.note_stroke
    hold, up = strokes.hold_end[rows], strokes.up[rows]
    t, out = _out_of_reach_along(poses, hold, up, C.RIDE_SAMPLES, wrist, model, C.HELD_REACH_TOL)
    cut = ~out[:, 0] & out.any(1)
    first = np.argmax(out, axis=1)
    return rows[cut], t[cut, first[cut] - 1]


def strike_limits(poses: PoseArrays, strokes: KeyStrokes, wrist: WristPath, model):
    """(rows, earliest strike time): a finger meets its key where the key starts down, so
    where the wrist is still arriving as the strike would start (a late, fast move into
    the chord), the key starts down at the first of STRIKE_SAMPLES instants of its strike
    from which it stays in its finger's reach from the wrist (``model``: posing's hand
    model, STRIKE_REACH_TOL) up to the onset: the key goes down faster, with the finger.
    A key out of reach at its onset is left as it is."""
    rows = poses.note_stroke
    strike, onset = strokes.strike[rows], strokes.onset[rows]
    t, out = _out_of_reach_along(poses, strike, onset, C.STRIKE_SAMPLES, wrist, model, C.STRIKE_REACH_TOL)
    cut = ~out[:, -1] & out.any(1)
    last_out = out.shape[1] - 1 - np.argmax(out[:, ::-1], axis=1)
    return rows[cut], t[cut, last_out[cut] + 1]


def finger_path(poses: PoseArrays, f, strokes: KeyStrokes, wrist: WristPath, fps) -> FingerPath:
    rows, pitch, xy, dropped = _finger_strokes(poses, f, strokes)
    strike, onset = strokes.strike[rows], strokes.onset[rows]
    hold, up = strokes.hold_end[rows].copy(), strokes.up[rows].copy()
    # Where the key is still down as the finger must go on (the other hand holds the same
    # key, or its next stroke comes sooner than the shortest hold and rise), it lets go alone.
    avail = strike[1:] - onset[:-1]
    rides = _rides(strokes, rows)
    late = (up[:-1] > strike[1:] - C.MIN_FREE_TIME) & ~rides
    hold[:-1] = np.where(late, np.minimum(hold[:-1], onset[:-1] + 0.5 * avail), hold[:-1])
    up[:-1] = np.where(late, np.minimum(up[:-1], onset[:-1] + 0.75 * avail), up[:-1])

    top = kb.key_top_z(pitch, xy[:, 1])
    pressed = kb.key_top_z(pitch, xy[:, 1], kb.KEY_PRESS_ANGLE)
    # on the key top as it goes down (keys.key_curves' profile) and at the top of its rise
    down_t, share = strike_keys(strokes, rows)
    down_z = kb.key_top_z(pitch[:, None], xy[:, 1:2], share * kb.KEY_PRESS_ANGLE)
    risen = kb.key_top_z(pitch, xy[:, 1], (1.0 - strokes.rise[rows]) * kb.KEY_PRESS_ANGLE)
    gap = strike[1:] - up[:-1]
    separate = np.append((gap >= C.APPROACH_TIME + C.LIFTOFF_TIME + C.MIN_FREE_TIME) & ~rides, True)
    rides = np.append(rides, False)
    approach_from = np.insert(separate[:-1], 0, True)

    keys = []  # (time, x, y, z, kind, moves_after)
    waits = _waiting_anchors(poses, f, wrist, strike, up, separate)
    # how far (x, y) the wrist moves from each hold end to the lift-off
    w_hold, w_lift = (interp_rows(tt, wrist.times, wrist.location[:, :2]) for tt in (hold, up + C.LIFTOFF_TIME))
    sh_lift = w_lift - w_hold
    # ... and from the top of its rise to the first key off it of a quick re-strike
    w_up, w_off = (interp_rows(tt, wrist.times, wrist.location[:, :2]) for tt in (up[:-1], up[:-1] + gap / 3))
    sh_off = w_off - w_up
    wi = 0
    for k in range(len(rows)):
        x, y = xy[k]
        while wi < len(waits) and waits[wi][0] < strike[k]:
            keys.append(waits[wi])
            wi += 1
        if approach_from[k]:
            keys.append((strike[k] - C.APPROACH_TIME, x, y, top[k] + C.APPROACH_LIFT, HOVER, False))
        keys += [(tt, x, y, z, CONTACT, False) for tt, z in zip(down_t[k], down_z[k])]
        keys.append((hold[k], x, y, pressed[k], CONTACT, False))
        # The finger rides its key all the way up (a key is never seen rising by
        # itself), then lifts off with the hand as it moves on.
        keys.append((up[k], x, y, risen[k], CONTACT, False))
        if rides[k]:  # and down again with it
            continue
        if separate[k]:
            lx, ly = (x, y) + sh_lift[k]
            keys.append((up[k] + C.LIFTOFF_TIME, lx, ly, top[k] + C.APPROACH_LIFT, HOVER, True))
        else:  # quick re-strike with this finger: up, across and down, lower
            full = C.APPROACH_TIME + C.LIFTOFF_TIME + C.MIN_FREE_TIME
            h = max(top[k], top[k + 1]) + gap[k] / full * C.APPROACH_LIFT
            nx, ny = xy[k + 1]
            ox, oy = (x, y) + sh_off[k]
            keys += [(up[k] + gap[k] / 3, ox, oy, h, HOVER, False), (up[k] + 2 * gap[k] / 3, nx, ny, h, HOVER, False)]
    keys += waits[wi:]
    if not keys:
        keys = [(0.0, *poses.tips[0, f - 1], WAIT, False)]
    a = np.array(keys, dtype=float)
    t, pos, kind, moves = a[:, 0], a[:, 1:4], a[:, 4].astype(int), a[:, 5].astype(bool)
    t, pos, kind, infl = _sample_moves(t, pos, kind, moves, wrist, fps)
    t, pos, kind = _add_sympathy(t, pos, kind, poses, f)
    return FingerPath(t, pos, kind, infl, dropped)


def hand_fingertips(poses: PoseArrays, strokes: KeyStrokes, wrist: WristPath, fps, size, other=()):
    """The five fingers' paths, spaced apart, clear of the ``other`` hand's fingertip
    target Curves, within reach of the wrist and above the keys, with the FK pose that
    reaches them; -> {finger: FingerPath} with final (deduplicated) keys."""
    paths = {f: finger_path(poses, f, strokes, wrist, fps) for f in range(1, 6)}
    _keep_apart(paths, poses)
    spaced, moved = _spaced_free_moves({f: dedupe(p.times, p.pos, p.kind) for f, p in paths.items()}, poses)
    # a fingertip the spacing moved beside a neighbour that is rising off its key passes over it
    final = {f: FingerPath(spaced[f][0], spaced[f][1], spaced[f][2], p.influence, p.dropped) for f, p in paths.items()}
    _keep_apart(final, poses, only=moved)
    reached = {}
    for f in paths:
        t, pos, kind = final[f].times, final[f].pos, final[f].kind
        t, pos, kind = _held_in_reach(t, pos, kind, f, wrist, poses.side, size)
        t, pos, kind = _within_reach(t, pos, kind, f, wrist, poses.side, size, other)
        reached[f] = (t, _above_keys(pos, kind), kind)  # (where the straight pieces between keys pass over black keys)
    # apart as targets first: where IK reaches further than posing's model (a target eased
    # from a stretch on its key, out of that model's reach) the pads are at the targets
    reached = _pads_apart(_pads_apart(reached), lambda t, tips: _as_reached(tips, wrist, t, poses.side, size))
    out = {}
    for f, p in paths.items():
        t, pos, kind = reached[f]
        t, pos, kind = _apart_in_frames(t, pos, kind, fps)
        pos = _above_keys(pos, kind)  # (again: a push apart may go down)
        blended = _while_blended(t, p.influence)
        loc, rot = _wrist_at(wrist, t[blended])
        fk = fk_angles(pos[blended], f, loc, rot, poses.side, size)
        out[f] = FingerPath(t, pos, kind, p.influence, p.dropped, fk, t[blended])
    return out


def _apart_in_frames(t, pos, kind, fps):
    """The keys without those Blender would merge into a neighbour (closer than
    KEY_FRAME_GAP frames): a key off the key (not CONTACT) that close to a CONTACT one,
    and a free key (not beside a stroke either) that close to the key before it or to
    one beside a stroke after it. A stroke's own keys stay, however close."""
    contact = kind == CONTACT
    fixed = _with_neighbours(contact)
    close = np.diff(t) < C.KEY_FRAME_GAP / fps
    near_prev, near_next = np.append(False, close), np.append(close, False)
    prev_contact, next_contact = np.append(False, contact[:-1]), np.append(contact[1:], False)
    next_fixed = np.append(fixed[1:], False)
    drop = ~contact & ((near_prev & (prev_contact | ~fixed)) | (near_next & (next_contact | (~fixed & next_fixed))))
    return t[~drop], pos[~drop], kind[~drop]


def _while_blended(t, influence):
    """Keys at times ``t`` where FK counts (IK influence below 1, and the keys either
    side of such a span); at least the first key, so every FK channel has one."""
    it, iv = influence.times, influence.values
    dips = np.flatnonzero(iv < 1.0)
    if not len(dips):
        return np.arange(len(t)) == 0
    lo, hi = it[np.maximum(dips - 1, 0)], it[np.minimum(dips + 1, len(it) - 1)]
    j = np.searchsorted(lo, t, side="right") - 1
    inside = (j >= 0) & (t <= hi[np.maximum(j, 0)])
    keep = _with_neighbours(inside)
    keep[0] |= not keep.any()
    return keep


def _with_neighbours(mask):
    """A bool mask over keys widened by one key on each side."""
    out = mask.copy()
    out[1:] |= mask[:-1]
    out[:-1] |= mask[1:]
    return out


def _spaced_free_moves(curves, poses: PoseArrays):
    """Free fingertips (away from their strokes: not on a key nor on the way on or off
    it) keep MIN_MOVING_GAP across x from their neighbours at every key of any of the
    five curves: a moving or waiting fingertip that would come closer is held off beside
    its neighbour (fingers move at different times, so a free finger flying to its next
    place would otherwise pass through one that is still down). A free thumb is held off
    beside the index but holds none off itself, and passes the others where the hand
    crosses over or under. ``curves``: finger -> (times, pos, kind); returns the same
    with keys added where a target was moved, and finger -> the times it was moved at."""
    sign = 1.0 if poses.side == "R" else -1.0
    T = np.unique(np.concatenate([curves[f][0] for f in range(1, 6)]))
    u = np.zeros((5, len(T)))
    fixed = np.zeros((5, len(T)), bool)
    for f in range(1, 6):
        t, pos, kind = curves[f]
        u[f - 1] = sign * np.interp(T, t, pos[:, 0])
        fixed[f - 1] = _fixed_at(t, kind, T)
    new = u.copy()
    new[1:] = in_finger_order(u[1:].T, ~fixed[1:].T, C.MIN_MOVING_GAP).T
    # the thumb then keeps its side of the index as that came out (it holds no finger
    # off: a free thumb waits under the hand), but where the hand crosses over or under
    # and no further than THUMB_HOLD_OFF_MAX (the index on its way past it, in a leap)
    free = ~fixed[0] & ~_crossing_at(poses, T)
    held = np.clip(u[0] - (new[1] - C.MIN_MOVING_GAP), 0.0, C.THUMB_HOLD_OFF_MAX)
    new[0] = np.where(free, u[0] - held, u[0])
    out = dict(curves)
    moved_at = {}
    for f in range(1, 6):
        moved = np.abs(new[f - 1] - u[f - 1]) > 1e-6
        moved_at[f] = T[moved]
        if not moved.any():
            continue
        tm, xm = T[moved], sign * new[f - 1][moved]
        # keys at the moved times (a key within MIN_KEY_STEP of one of its own is that
        # key; moved times are never inside a stroke), then x moved there and at its own keys
        t, pos, kind = curves[f]
        t, pos, kind = _insert_free_keys(t, pos, kind, tm, min_step=C.MIN_KEY_STEP)
        own = np.isin(t, tm)
        pos = pos.copy()
        pos[own, 0] = np.interp(t[own], tm, xm)
        out[f] = dedupe(t, pos, kind)
    return out, moved_at


def _fixed_at(t, kind, times):
    """(len(times),) bool: at ``times`` the finger is on its key or on its way on or off
    it (a CONTACT key on either side)."""
    i = np.searchsorted(t, times)
    lo, hi = np.clip(i - 1, 0, len(t) - 1), np.clip(i, 0, len(t) - 1)
    return (kind[lo] == CONTACT) | (kind[hi] == CONTACT)


def _close_times(T, P, a, b):
    """Times to look at targets a and b (``P``: (5, n, 3) at ``T``, straight between):
    in each interval of ``T`` where they come nearer than PAD_GAP, the closest moment
    and every PAD_GAP_STEP."""
    d0, d1 = P[a, :-1] - P[b, :-1], P[a, 1:] - P[b, 1:]
    step = d1 - d0
    s = np.clip(-(d0 * step).sum(1) / np.maximum((step * step).sum(1), 1e-18), 0.0, 1.0)
    i = np.flatnonzero(np.linalg.norm(d0 + s[:, None] * step, axis=1) < C.PAD_GAP)
    dt = T[i + 1] - T[i]
    n = np.ceil(dt / C.PAD_GAP_STEP).astype(int)
    k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    return np.concatenate([T[i] + s[i] * dt, np.repeat(T[i], n) + k * np.repeat(dt / n, n)])


def _as_reached(tips, wrist: WristPath, t, side, size):
    """Targets ``tips`` (5, n, 3) of the five fingers at times ``t`` (n,) as far as each
    finger reaches them from the wrist then (posing's model, no slack): where IK leaves
    the pads."""
    loc, r = wrist_frames(*_wrist_at(wrist, t), side)
    model = hand_model(size)
    return np.stack(
        [
            to_world(into_workspace(model, i, to_hand(p, loc, r, side), slack=0.0), loc, r, side)
            for i, p in enumerate(tips)
        ]
    )


def _pads_apart(curves, reached=None):
    """Fingertip targets of a hand kept PAD_GAP apart (in 3D) after the pull into reach,
    which moves each finger's free targets on its own and can bring two together (both
    pulled towards the wrist, or one pulled next to a neighbour on its key): where two
    come closer, the free one (not on its key nor on its way on or off it; both, half
    each) is pushed away from the other, the push coming and going at PAD_GAP_SPEED and
    gone by its contacts. The push is about PAD_GAP at most, so it makes no jump.
    ``curves``: finger -> (times, pos, kind); returns the same. With ``reached``
    (times (n,), the five fingers' targets then (5, n, 3) -> the same) the distances are
    those of the places the fingers reach (a target out of reach leaves its pad short of
    it, nearer its neighbour), looked at again where the pushed targets are: a target
    pushed out of reach moves its pad less than the push, which is made up there."""
    T = np.unique(np.concatenate([curves[f][0] for f in range(1, 6)]))
    pairs = [(a, b) for a in range(5) for b in range(a + 1, 5)]

    def targets(T):
        return np.stack([interp_rows(T, curves[f][0], curves[f][1]) for f in range(1, 6)])

    def at(T, P):
        return P if reached is None else reached(T, P)

    P = at(T, targets(T))
    extra = np.concatenate([_close_times(T, P, a, b) for a, b in pairs])
    if not len(extra):
        return curves
    T = np.union1d(T, extra)
    aim = targets(T)
    P = at(T, aim)
    free = np.stack([~_fixed_at(curves[f][0], curves[f][2], T) for f in range(1, 6)]).astype(float)
    push = np.zeros_like(P)
    for look in range(2):  # pushed targets out of reach move their pads less: once more from there
        if look:
            moved = np.flatnonzero(np.abs(push).max(axis=(0, 2)) > 0)
            if not len(moved):
                break
            P = P.copy()
            P[:, moved] = at(T[moved], aim[:, moved] + push[:, moved]) - push[:, moved]
        for _ in range(3):  # (a push may bring a third finger near)
            for a, b in pairs:
                d = (P[a] + push[a]) - (P[b] + push[b])
                n = np.linalg.norm(d, axis=1)
                short = np.maximum(C.PAD_GAP - n, 0.0) * (free[a] + free[b] > 0)
                if not short.any():
                    continue
                u = np.where(n[:, None] > 1e-9, d / np.maximum(n, 1e-9)[:, None], [0.0, 0.0, 1.0])
                k = (short / np.maximum(free[a] + free[b], 1.0))[:, None] * u
                push[a] += free[a][:, None] * k
                push[b] -= free[b][:, None] * k
    out = dict(curves)
    for f in range(1, 6):
        mag = np.linalg.norm(push[f - 1], axis=1)
        pushed = np.flatnonzero(mag > 0)
        if not len(pushed):
            continue
        # the push at PAD_GAP_SPEED either side of each run of pushed moments (the ramps'
        # ends are keys too), in the direction of the nearest moment it was pushed
        first = pushed[np.insert(np.diff(pushed) > 1, 0, True)]
        last = pushed[np.append(np.diff(pushed) > 1, True)]
        ends = np.concatenate([T[first] - mag[first] / C.PAD_GAP_SPEED, T[last] + mag[last] / C.PAD_GAP_SPEED])
        Tf = np.union1d(T, ends[(ends > T[0]) & (ends < T[-1])])
        at = np.searchsorted(Tf, T[pushed])
        m = np.zeros(len(Tf))
        m[at] = mag[pushed]
        t, pos, kind = curves[f]
        eased = np.minimum(
            gradual(Tf, m, C.PAD_GAP_SPEED), C.PAD_GAP_SPEED * np.interp(Tf, t, _time_to_contact(t, kind))
        )
        j = np.clip(np.searchsorted(at, np.arange(len(Tf))), 1, max(len(at) - 1, 1))
        lo, hi = np.minimum(j - 1, len(at) - 1), np.minimum(j, len(at) - 1)
        near = np.where(np.abs(Tf - Tf[at[lo]]) <= np.abs(Tf[at[hi]] - Tf), lo, hi)
        shift = eased[:, None] * push[f - 1][pushed[near]] / mag[pushed[near]][:, None]
        keys = Tf[_with_neighbours(eased > 0)]
        t, pos, kind = _insert_free_keys(t, pos, kind, keys[~np.isin(keys, t)])
        sel = kind != CONTACT
        pos = pos.copy()
        pos[sel] += interp_rows(t[sel], Tf, shift)
        out[f] = dedupe(t, pos, kind)
    return out


def _crossing_at(poses: PoseArrays, t):
    """(len(t),) bool: at times t the hand is in a crossover (the chord sounding or the
    next one passes the thumb under or a finger over)."""
    chord = np.clip(np.searchsorted(poses.onset, t), 0, len(poses.onset) - 1)
    return poses.crossing[chord] | poses.crossing[np.maximum(chord - 1, 0)]


def _wrist_at(wrist: WristPath, t) -> tuple[np.ndarray, np.ndarray]:
    return interp_rows(t, wrist.times, wrist.location), interp_rows(t, wrist.times, wrist.rotation)


def _within_reach(t, pos, kind, f, wrist: WristPath, side, size, other=()):
    """Free targets (neither CONTACT keys nor the approach and lift-off keys beside a
    stroke) moved inside the finger's reach from the wrist as it is at that moment
    (REACH_SLACK inside) and above the keys (finger_reach); keys are added at the
    wrist's keys inside free spans (a waiting target stays in reach while the hand
    moves), and an idle hand's move aside (``WristPath.away``) is added to them. First
    they are moved clear of the ``other`` hand's fingertips (hands_apart), with keys
    added where those come near; where reach brings one back near them, it goes over
    them (hands_apart.over). Last, next to a key left as it is out of reach, the pull
    comes and goes smoothly (``_stretch_eased``)."""
    wt = wrist.times[(wrist.times > t[0] - 1.0) & (wrist.times < t[-1] + 1.0)]
    wt = dedupe(np.union1d(wt, near_times(t, pos, other)))[0]
    t, pos, kind = _insert_free_keys(t, pos, kind, wt, min_step=C.MIN_KEY_STEP)
    # the approach and lift-off keys next to a stroke stay (they lead straight on or off
    # the key; projecting them too puts more pads into other keys, docs/tuning-log.md)
    free = np.flatnonzero(~_with_neighbours(kind == CONTACT))
    if not len(free):
        return t, pos, kind
    pos = pos.copy()
    pos[free] += wrist.away_at(t[free])  # an idle hand's fingers go aside with it
    pos[free] = clear_of(t[free], pos[free], other, side)
    pos[free] = reachable_above_keys(pos[free], f, *_wrist_at(wrist, t[free]), side, size)
    # where that left it by the other hand's: over it, as far as the finger reaches
    raised = over(t[free], pos[free], other, side)
    up = raised[:, 2] > pos[free, 2]
    if up.any():
        pos[free[up]] = reachable_above_keys(raised[up], f, *_wrist_at(wrist, t[free[up]]), side, size)
    return _stretch_eased(t, pos, kind, free, f, wrist, side, size)


def _stretch_eased(t, pos, kind, free, f, wrist: WristPath, side, size):
    """The free targets (indices ``free``, pulled into reach) next to a key left as it is
    (a stroke's, its approach and lift-off keys) that is out of the relaxed workspace (a
    finger stretched on a held key, a lift-off or approach the wrist has left or not
    reached yet) blended, in the hand's frame, from that key's place: fully at it,
    the pulled place LIFTOFF_TIME after it and APPROACH_TIME before it (less where the
    free span is shorter), the more the farther out it is (STRETCH_EASED). The target
    goes from the stretch into reach smoothly rather than within a key (a fast leap off
    a held key)."""
    fixed = np.flatnonzero(~np.isin(np.arange(len(t)), free))
    if not len(fixed) or not len(free):
        return t, pos, kind
    model = hand_model(size)
    loc, r = wrist_frames(*_wrist_at(wrist, t), side)
    h = to_hand(pos, loc, r, side)
    stretch = np.linalg.norm(h[fixed] - into_workspace(model, f - 1, h[fixed], relaxed_slack(size, f)), axis=1)
    lo, hi = C.STRETCH_EASED
    share = np.clip((stretch - lo) / (hi - lo), 0.0, 1.0)  # of the blend: a small pull is no jump
    j = np.searchsorted(fixed, free)  # the fixed keys either side of each free one
    before, after = np.maximum(j - 1, 0), np.minimum(j, len(fixed) - 1)
    span = np.where((j > 0) & (j < len(fixed)), t[fixed[after]] - t[fixed[before]], np.inf)
    blend = np.zeros((len(free), 1))
    to = np.zeros((len(free), 3))
    for end, ramp, has in ((before, C.LIFTOFF_TIME, j > 0), (after, C.APPROACH_TIME, j < len(fixed))):
        w = 1.0 - minimum_jerk(np.abs(t[free] - t[fixed[end]]) / np.minimum(ramp, span))
        w = np.where(has, w * share[end], 0.0)[:, None]
        to += w * h[fixed[end]]
        blend += w
    moved = np.flatnonzero(blend[:, 0] > 0.0)
    if not len(moved):
        return t, pos, kind
    i = free[moved]
    pos = pos.copy()
    pos[i] = to_world((1.0 - blend[moved]) * h[i] + to[moved], loc[i], r[i], side)
    return t, pos, kind


def _held_in_reach(t, pos, kind, f, wrist: WristPath, side, size):
    """Targets on a key in its holds (CONTACT keys where the key is still, with keys added
    at the wrist's keys there) moved along the key's top into the finger's reach from the
    wrist as it is at that moment (finger_reach.reachable_on_key): where the wrist sets
    off or rises while a key is still down, the pad slides on its key instead of IK
    leaving it short of the target, above the key or in it. The stroke's other CONTACT
    keys (the strike, the rise) take the nearest hold key's place on the key, so the
    target does not slide while the key moves; a finger riding its key into its next
    stroke (struck again from part-way up) takes the first hold's place up to the top of
    the rise, the second's from there."""

    def still(pos, kind):  # spans on a key held down (not resting part of the way up)
        down = np.isclose(pos[:, 2], kb.key_top_z(key_under(pos[:, 0], pos[:, 1]), pos[:, 1], kb.KEY_PRESS_ANGLE))
        same = (pos[:-1] == pos[1:]).all(axis=1) & down[:-1]
        return (kind[:-1] == CONTACT) & (kind[1:] == CONTACT) & same

    if len(t) < 2:
        return t, pos, kind
    inside = still(pos, kind)
    j = np.clip(np.searchsorted(t, wrist.times, side="right") - 1, 0, len(t) - 2)
    add = (wrist.times > t[j]) & (wrist.times < t[j + 1]) & inside[j]
    add &= np.minimum(wrist.times - t[j], t[j + 1] - wrist.times) >= C.MIN_KEY_STEP
    t, pos, kind = _insert_keys(t, pos, kind, wrist.times[add], CONTACT)
    inside = still(pos, kind)
    contact = kind == CONTACT
    run = np.cumsum(~contact)
    hold = np.zeros(len(t), bool)
    hold[:-1] |= inside
    hold[1:] |= inside
    if not hold.any():
        return t, pos, kind
    h = np.flatnonzero(hold)
    moved = pos.copy()
    moved[h] = reachable_on_key(pos[h], f, *_wrist_at(wrist, t[h]), side, size)
    # the other keys of a stroke (one run of CONTACT keys): the shift of the hold key of
    # their run before or after them; between two holds (a ride's), the one before up to
    # the top of the rise, the one after from there (the target moves at the top)
    other = np.flatnonzero(contact & ~hold)
    k = np.searchsorted(h, other)
    lo, hi = h[np.maximum(k - 1, 0)], h[np.minimum(k, len(h) - 1)]
    lo_in, hi_in = run[lo] == run[other], run[hi] == run[other]
    lo, hi = np.where(lo_in, lo, hi), np.where(hi_in, hi, lo)
    same = lo_in | hi_in
    other, lo, hi = other[same], lo[same], hi[same]
    after = ~lo_in[same]
    for first_hold in np.unique(lo[lo != hi]):  # (each ride: its keys between the holds)
        keys = np.flatnonzero(lo == first_hold)
        after[keys] = keys > keys[np.argmax(pos[other[keys], 2])]
    near = np.where(after, hi, lo)
    shift = moved[near, :2] - pos[near, :2]
    moving = np.abs(shift).max(axis=1) > 0.0
    moved[other[moving]] = on_key_at(pos[other[moving]], pos[other[moving], :2] + shift[moving])
    return t, moved, kind


def _keep_apart(paths, poses: PoseArrays, only=None):
    """Fingertips of a hand do not pass through each other. Waiting places are in
    finger order per chord (fingering.free_fingers); but fingers move at different
    times (a finger
    holds its key while the others go on), so a moving or waiting fingertip that comes
    closer than MIN_FINGERTIP_GAP across x to a neighbour, as it is at that moment,
    passes (or waits) over it, CROSS_CLEARANCE above. The thumb may pass its neighbour
    while the hand crosses over or under, and the thumb and the index wait side by side,
    but an index in the thumb's place (within MIN_FINGERTIP_GAP across and along the
    keys) rises over it: the thumb lifts off to strike its key again beneath it.
    Run again after the spacing with ``only`` (finger -> the times _spaced_free_moves
    moved it): only a finger's free keys at the times it or a neighbour was moved rise
    (a fingertip moved beside a neighbour rising off its key goes over it), and a thumb
    held off over an index rising off its key goes over it (the index stays)."""
    sign = 1.0 if poses.side == "R" else -1.0
    for f in range(1, 6):
        p = paths[f]
        free = p.kind != CONTACT
        if only is not None:
            free &= np.isin(p.times, np.concatenate([only.get(q, []) for q in (f - 1, f, f + 1)]))
        free = np.flatnonzero(free)
        waiting = p.kind[free] == WAIT
        t, u = p.times[free], sign * p.pos[free, 0]
        thumb_free = _crossing_at(poses, t)
        z = p.pos[free, 2].copy()
        for q_f, side in ((f - 1, 1.0), (f + 1, -1.0)):
            if not 1 <= q_f <= 5 or (only is not None and (f, q_f) == (2, 1)):  # (then the thumb goes over)
                continue
            q = paths[q_f]
            dx = u - sign * np.interp(t, q.times, q.pos[:, 0])
            # (after the spacing: not where it left a finger at the gap, give or take rounding)
            close = side * dx < C.MIN_FINGERTIP_GAP - (0.0 if only is None else C.MIN_KEY_STEP)
            if {f, q_f} == {1, 2}:  # the thumb waits under or beside the index, as it plays
                plays = ~thumb_free & ~waiting
                if only is not None and f == 1:  # (but a thumb the spacing held off over an
                    # index rising off its key passes over that)
                    plays |= np.interp(t, q.times, _time_to_contact(q.times, q.kind)) < C.LIFTOFF_TIME
                close &= plays
                if f == 2:  # ... except an index right over the thumb: it rises over it
                    dy = p.pos[free, 1] - np.interp(t, q.times, q.pos[:, 1])
                    close |= np.hypot(dx, dy) < C.MIN_FINGERTIP_GAP
            over = np.interp(t, q.times, q.pos[:, 2]) + C.CROSS_CLEARANCE
            z = np.where(close, np.maximum(z, over), z)
        lift = np.zeros(len(p.times))
        lift[free] = z - p.pos[free, 2]
        # at once, so the next finger sees this one raised and passes over it, not level
        p.pos[:, 2] += np.minimum(
            gradual(p.times, lift, C.CROSS_LIFT_SPEED), C.CROSS_LIFT_SPEED * _time_to_contact(p.times, p.kind)
        )


def _time_to_contact(t, kind):
    """Time from each key to the nearest CONTACT key (0 at contacts, inf without any)."""
    ct = t[kind == CONTACT]
    if not len(ct):
        return np.full(len(t), np.inf)
    i = np.searchsorted(ct, t)
    before = np.abs(t - ct[np.clip(i - 1, 0, len(ct) - 1)])
    after = np.abs(ct[np.clip(i, 0, len(ct) - 1)] - t)
    return np.minimum(before, after)


def _waiting_anchors(poses: PoseArrays, f, wrist: WristPath, strike, up, separate):
    """(arrive, leave) anchor pairs at the waiting places of the chords finger f does not
    play, clipped into the finger's free intervals (between lift-off and approach): from
    the chord's onset, when the wrist is there, to when the wrist would leave it at ease."""
    idle = np.flatnonzero(~poses.instructed[:, f - 1])
    if not len(idle):
        return []
    # Arrive with the wrist, at the chord's onset, and set off when the wrist would leave
    # at ease: where it leaves later and fast (keys held), the move is spread over the wait
    # (made against the wrist, _sample_moves) rather than squeezed into the wrist's. A
    # free thumb, under the hand, arrives with the fingers that strike the chord, when
    # they start their approach (later, it met the other hand's thumb on its way).
    t_arr, t_lv = poses.onset[idle], wrist.at_ease[idle]
    if f == 1:
        t_arr = t_arr - C.APPROACH_TIME - poses.strike_time[idle]
    j = np.searchsorted(strike - C.APPROACH_TIME, t_arr, side="right")  # strokes started before
    prev_free = np.full(len(idle), -np.inf)
    next_free = np.full(len(idle), np.inf)
    ok_gap = np.ones(len(idle), bool)
    if len(strike):
        before, after = np.maximum(j - 1, 0), np.minimum(j, len(strike) - 1)
        prev_free = np.where(j > 0, up[before] + C.LIFTOFF_TIME + C.MIN_MOVE_TIME, -np.inf)
        next_free = np.where(j < len(strike), strike[after] - C.APPROACH_TIME - C.MIN_MOVE_TIME, np.inf)
        ok_gap = (j == 0) | separate[before]  # no free time inside a quick re-strike
    arrive = np.maximum(t_arr, prev_free)
    leave = np.minimum(t_lv, next_free)
    leave = np.where(np.isinf(leave), arrive, leave)
    ok = ok_gap & (leave >= arrive)
    out = []  # the finger moves on from its last key at each place
    for i, a_, l_ in zip(idle[ok], arrive[ok], leave[ok]):
        x, y, z = poses.tips[i, f - 1]
        stays = l_ > a_ + C.MIN_KEY_STEP
        out.append((a_, x, y, z, WAIT, not stays))
        if stays:
            out.append((l_, x, y, z, WAIT, True))
    return out


def _sample_moves(t, pos, kind, moves, wrist: WristPath, fps):
    """Replace every moving segment (a key with ``moves`` to the next key) by minimum-jerk
    samples made against the wrist (the hand carries the fingertip: it rises with the
    wrist's arc and goes with the wrist's move); IK influence dips in long ones."""
    seg = np.flatnonzero(moves[:-1] & (t[1:] > t[:-1] + C.MIN_KEY_STEP))
    t0, t1 = t[seg], t[seg + 1]
    st, tau, w = window_samples(t0, t1, transition_segments(t1 - t0, fps))
    p0, p1 = pos[seg][w], pos[seg + 1][w]

    # against the wrist (its move aside left out: _within_reach adds that): the fingertip
    # is carried by the hand and moves from its place relative to it at the start to its
    # place at the end
    def carried(x):
        return interp_rows(x, wrist.times, wrist.location) - wrist.away_at(x)

    c0, c1, s = carried(t0)[w], carried(t1)[w], minimum_jerk(tau)[:, None]
    sp = carried(st) + (1 - s) * (p0 - c0) + s * (p1 - c1)
    inner = (tau > 0) & (tau < 1)
    t = np.concatenate([t, st[inner]])
    pos = np.concatenate([pos, sp[inner]])
    kind = np.concatenate([kind, np.full(inner.sum(), HOVER)])
    order = np.argsort(t, kind="stable")
    long_ = (t1 - t0) >= C.IK_BLEND_MIN_TIME
    if long_.any():
        it = np.stack([t0[long_], 0.5 * (t0 + t1)[long_], t1[long_]], axis=1).ravel()
        iv = np.tile([1.0, C.IK_FREE_INFLUENCE, 1.0], long_.sum())
        it, iv = dedupe(it, iv)
        infl = Curve(it, iv, LINEAR)
    else:
        infl = Curve(t[order][:1], np.ones(1), LINEAR)
    return t[order], pos[order], kind[order], infl


def _add_sympathy(t, pos, kind, poses: PoseArrays, f):
    """Eq. 18-19 dips of this finger while it waits and others strike."""
    striking = poses.striking
    dep = dependence(striking)[:, f - 1]
    drop = np.where(poses.instructed[:, f - 1], 0.0, dep * Y_MAX)
    lead = C.APPROACH_TIME + poses.strike_time
    ot, ov = sympathy_offsets(poses.onset, lead, drop)
    if not len(ot):
        return t, pos, kind
    # Only where the finger is free: keys inside a stroke (between CONTACT keys) stay.
    t, pos, kind = _insert_free_keys(t, pos, kind, ot)
    free = kind != CONTACT
    pos[free, 2] += np.interp(t[free], ot, ov, left=0.0, right=0.0)
    return t, pos, kind


def _above_keys(pos, kind):
    """Raise free keys so the straight pieces on both sides clear every key top."""
    if len(pos) < 2:
        return pos
    seg_floor = pad_floor(pos[:-1, 0], pos[1:, 0], pos[:-1, 1], pos[1:, 1])
    need = np.maximum(np.append(seg_floor, -np.inf), np.insert(seg_floor, 0, -np.inf))
    free = kind != CONTACT
    pos = pos.copy()
    pos[free, 2] = np.maximum(pos[free, 2], need[free])
    return pos


def _insert_free_keys(t, pos, kind, times, min_step=0.0):
    """WAIT keys added at ``times`` (positions interpolated on the curve) where the finger
    is free: not inside a stroke (between two CONTACT keys) and, with ``min_step``, not
    closer than that to a key the curve has."""
    i = np.searchsorted(t, times)
    lo, hi = np.clip(i - 1, 0, len(t) - 1), np.clip(i, 0, len(t) - 1)
    keep = ~((i > 0) & (i < len(t)) & (kind[lo] == CONTACT) & (kind[hi] == CONTACT))
    if min_step:
        keep &= np.minimum(np.abs(t[lo] - times), np.abs(t[hi] - times)) >= min_step
    return _insert_keys(t, pos, kind, times[keep], WAIT)


def _insert_keys(t, pos, kind, times, new_kind):
    """Keys of kind ``new_kind`` added at ``times``, positions interpolated on the curve."""
    if not len(times):
        return t, pos, kind
    new = interp_rows(times, t, pos)
    t = np.concatenate([t, times])
    pos = np.concatenate([pos, new])
    kind = np.concatenate([kind, np.full(len(times), new_kind)])
    order = np.argsort(t, kind="stable")
    return t[order], pos[order], kind[order]
