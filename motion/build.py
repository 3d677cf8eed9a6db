"""Entry point of the motion stage: key poses -> curves for the hands, keys and pedals."""

import numpy as np

from ..assets.hand_size import HandSize
from ..posing.kinematics import hand_model, mirror_points
from ..posing.model import PosePlan
from ..score.model import Note
from . import constants as C
from .fingertips import hand_fingertips, legato_limits, ride_limits, strike_limits
from .keys import key_curves, pedal_curves
from .legato import compensation_room, in_reach, keys_to_wait_for, last_chord, legato_arrivals, palm_height, reach_gap
from .model import LINEAR, Curve, HandMotion, PerformanceMotion, Unheld, interp_rows
from .posing_input import PoseArrays, hand_poses
from .reaching import minimum_jerk
from .timing import key_timing, release_by, rise_by, strike_by
from .wrist_arc import wrist_path


def _wrist(hp: PoseArrays, strokes, fps, size):
    approach = hp.strike_time + C.APPROACH_TIME
    away = np.array(C.IDLE_AWAY)
    if hp.side == "L":
        away = mirror_points(away)
    arrive = legato_arrivals(hp, strokes, size)
    return wrist_path(
        hp.onset,
        hp.last_onset,
        hp.release,
        approach,
        hp.velocity,
        hp.location,
        hp.rotation,
        fps,
        idle_away=away,
        arrive=arrive,
        compensation=compensation_room(hp, strokes, size),
        hold_until=keys_to_wait_for(hp, strokes, size, arrive),
        palm=palm_height(hp, size),
    )


def _leap_releases(hp: PoseArrays, wrist, strokes, size: HandSize):
    """(rows, latest key-up time): a note still down as its hand moves on, its key out of
    its finger's reach already at its own pose (a chord posing could not meet), is back
    up (its finger off the key) once the wrist is HOLD_REACH (as far as a held finger can
    follow) along its way to the next chord."""
    rows, chord = hp.note_stroke, last_chord(hp, strokes)
    # as far as the wrist goes before the next onset (a legato arrival stops short)
    step = np.append(np.linalg.norm(wrist.arrive_location - hp.location[:-1], axis=1), 0.0)
    # only keys out of reach from their own pose, where _reach_releases cannot judge
    mine = np.arange(len(rows))
    off = reach_gap(hand_model(size), hp, mine, hp.location[hp.note_chord], hp.rotation[hp.note_chord])
    leap = (step[chord] > C.HOLD_REACH) & (off >= C.HELD_REACH_TOL)
    rows, chord = rows[leap], chord[leap]
    # time at which the minimum-jerk wrist path has covered HOLD_REACH of its step
    tau = np.linspace(0.0, 1.0, 201)
    at = np.interp(C.HOLD_REACH / step[chord], minimum_jerk(tau), tau)
    leave = wrist.leave[chord]
    # the key is back up (the finger off it) by then (release_by starts it rising sooner)
    return rows, leave + at * (hp.onset[chord + 1] - leave)


def _leaps(hp: PoseArrays, strokes, rows):
    """(len(rows),) bool: of these keystrokes (rows of the hand's notes) let go early, those
    whose hand moves on by more than HOLD_REACH (farther than a held finger follows) and
    could not hold them to their end (less UNHELD_ALLOWANCE) and still travel to the next
    chord in time, as fast as it leaps (FAST_TRANSITION_TIME, FAST_LEAP_SPEED)."""
    chord = last_chord(hp, strokes)
    nxt = np.minimum(chord + 1, len(hp.onset) - 1)
    dist = np.linalg.norm(hp.location[nxt] - hp.location[chord], axis=1)
    need = np.minimum(strokes.hold_end[hp.note_stroke], hp.note_end - C.UNHELD_ALLOWANCE)
    late = hp.onset[nxt] - need < C.FAST_TRANSITION_TIME + dist / C.FAST_LEAP_SPEED
    leap = (nxt > chord) & (dist > C.HOLD_REACH) & late
    return np.isin(rows, hp.note_stroke[leap])


def _reach_releases(hp: PoseArrays, wrist, strokes, size: HandSize):
    """(rows, latest key-up time): a key still held as its hand sets off for a chord it
    is not part of is back up by the last moment the wrist, on its way, leaves it in
    reach of its finger (the finger's workspace by posing's model, which key poses meet,
    with no REACH_SLACK; HELD_REACH_TOL): IK would otherwise drag the pad off its place,
    across the key and into its neighbours, or up off it. A key out of reach already at
    its onset (a chord posing could not meet) is left as it is."""
    model = hand_model(size)
    rows, onset, hold = hp.note_stroke, strokes.onset[hp.note_stroke], strokes.hold_end[hp.note_stroke]
    # the wrist leaves the last chord the key sounds in (it is instructed in that pose)
    start = np.maximum(onset, wrist.leave[last_chord(hp, strokes)])
    moving = np.flatnonzero(start < hold)
    rows, onset, hold, start = rows[moving], onset[moving], hold[moving], start[moving]
    # samples per key: its onset (is it in reach at all), when the wrist sets off, the
    # wrist's keys on the way (the path is linear between them) and the hold's end
    lo = np.searchsorted(wrist.times, start, side="right")
    hi = np.maximum(np.searchsorted(wrist.times, hold, side="left"), lo)
    count = hi - lo + 3
    first = np.cumsum(count) - count
    note = np.repeat(np.arange(len(rows)), count)
    k = np.arange(note.size) - first[note]
    t = wrist.times[np.clip(lo[note] + k - 2, 0, len(wrist.times) - 1)]
    t = np.select([k == 0, k == 1, k == count[note] - 1], [onset[note], start[note], hold[note]], t)
    loc, r = interp_rows(t, wrist.times, wrist.location), interp_rows(t, wrist.times, wrist.rotation)
    out = ~in_reach(model, hp, moving[note], loc, r, C.HELD_REACH_TOL)
    never = np.iinfo(np.int64).max
    first_out = np.minimum.reduceat(np.where(out & (k > 0), k, never), first) if len(first) else first
    i = np.flatnonzero(~out[first] & (first_out != never))
    # by the sample before (the setting off itself if the key is out of reach from there)
    return rows[i], t[first[i] + np.maximum(first_out[i] - 1, 1)]


def _hand_motion(hp: PoseArrays, strokes, wrist, fps, size, other=None):
    """(HandMotion, dropped strokes); its free fingertips clear of ``other`` (the other
    hand's HandMotion)."""
    clear = tuple(other.fingertip_targets.values()) if other is not None else ()
    paths = hand_fingertips(hp, strokes, wrist, fps, size, clear)
    motion = HandMotion(
        hand=hp.side,
        wrist_location=Curve(wrist.times, wrist.location, LINEAR),
        wrist_rotation=Curve(wrist.times, wrist.rotation, LINEAR),
        fingertip_targets={f: Curve(p.times, p.pos, LINEAR) for f, p in paths.items()},
        ik_influence={f: p.influence for f, p in paths.items()},
        fk_angles={bone: Curve(p.fk_times, v, LINEAR) for p in paths.values() for bone, v in p.fk.items()},
    )
    return motion, sum(p.dropped for p in paths.values())


def fingertip_spacing(hand: HandMotion):
    """Smallest distance between neighbouring fingertip targets of a hand over time, in
    3D and across x for fingers 2-5 (negative: passed over), the share of moments with
    two neighbours closer than MIN_FINGERTIP_GAP, and the fastest target speed (m/s),
    sampled at every key of the five curves."""
    curves = [hand.fingertip_targets[f] for f in range(1, 6)]
    t = np.unique(np.concatenate([c.times for c in curves]))
    p = np.stack([interp_rows(t, c.times, c.values) for c in curves])
    d3 = np.linalg.norm(p[1:] - p[:-1], axis=2)
    sign = 1.0 if hand.hand == "R" else -1.0
    dx = (sign * (p[2:, :, 0] - p[1:-1, :, 0])).min()
    speed = max(
        float((np.linalg.norm(np.diff(c.values, axis=0), axis=1) / np.diff(c.times)).max(initial=0.0)) for c in curves
    )
    return {
        "min_fingertip_distance": float(d3.min()),
        "min_fingertip_x_gap": float(dx),
        "share_of_keys_closer_than_gap": float(np.mean(d3.min(axis=0) < C.MIN_FINGERTIP_GAP)),
        "max_fingertip_speed": speed,
    }


def build_motion(pose_plan: PosePlan, fps: float = 30.0) -> PerformanceMotion:
    """Curves (seconds) for the performance of ``pose_plan`` played from its optimised
    key poses, by the hand they were solved for (its size sets how far the free
    fingertips reach from the wrist). ``fps`` sets how densely transitions are sampled
    and the shortest visible key release; every key time is exact in seconds whatever
    the frame rate.
    """
    performance, hand_size = pose_plan.performance, pose_plan.hand_size
    strokes = key_timing(performance.notes, fps)
    row_of = {n: int(r) for n, r in zip(performance.notes, strokes.stroke_of)}
    hands: dict[str, HandMotion] = {}
    report: dict[str, float] = {}
    plans = {
        side: hand_poses(side, sorted(hp.optimised, key=lambda kp: kp.time), row_of, strokes)
        for side, hp in pose_plan.hands.items()
        if hp.optimised
    }
    wrists = {side: _wrist(hp, strokes, fps, hand_size) for side, hp in plans.items()}
    # Keys rise early where their finger must leave (a leap, or its next stroke); a key
    # both hands play (the same note in both parts) stays down for the later one.
    latest = np.full(len(strokes), -np.inf)
    why = np.zeros(len(strokes), np.int64)  # index into UNHELD_REASONS of the limit that set ``latest``
    for side, hp in plans.items():
        limits = (
            _leap_releases(hp, wrists[side], strokes, hand_size),
            legato_limits(hp, strokes),
            _reach_releases(hp, wrists[side], strokes, hand_size),
        )
        hand_latest = np.full(len(strokes), np.inf)
        hand_why = np.zeros(len(strokes), np.int64)
        for k, (r, b) in enumerate(limits, start=1):
            sooner = b < hand_latest[r]
            hand_latest[r[sooner]], hand_why[r[sooner]] = b[sooner], k
        # out of reach because the hand must leave for a chord it could not reach in time
        reach = np.flatnonzero(hand_why == 3)
        hand_why[reach[_leaps(hp, strokes, reach)]] = 1
        # the finger needed for its next note, which strikes this very key again
        needed = np.flatnonzero(hand_why == 2)
        again = np.minimum(needed + 1, len(strokes) - 1)
        same = (strokes.pitch[again] == strokes.pitch[needed]) & (again > needed)
        same &= np.isclose(strokes.strike[again] - C.MIN_FREE_TIME, hand_latest[needed])
        hand_why[needed[same]] = 0
        mine = hp.note_stroke[hand_latest[hp.note_stroke] > latest[hp.note_stroke]]
        latest[mine], why[mine] = hand_latest[mine], hand_why[mine]
    cut = np.flatnonzero(np.isfinite(latest))
    before = strokes.hold_end.copy()
    strokes = release_by(strokes, cut, latest[cut])
    # a limit that leaves the key down as long as it was is not why it rises early: its
    # own timing is (the key is struck again, by either hand)
    why[strokes.hold_end > before - C.MIN_KEY_STEP] = 0
    model = hand_model(hand_size)
    for side, hp in plans.items():
        # the fingers ride their keys up, faster where the hand moves on, and meet them
        # where they start down (the two change different times of a stroke)
        strokes = rise_by(strokes, *ride_limits(hp, strokes, wrists[side], model))
        strokes = strike_by(strokes, *strike_limits(hp, strokes, wrists[side], model))
    report["notes_released_early"] = int((strokes.hold_end < before - C.MIN_KEY_STEP).sum())
    unheld = _unheld(performance.notes, strokes, why)
    report["notes_not_held"] = len(unheld)
    fingered = np.zeros(len(strokes), bool)
    for hp in plans.values():
        fingered[hp.note_stroke] = True
    report["keys_without_finger"] = int((~fingered).sum())  # notes the fingering left out
    # The first hand as it would be alone, the second clear of it, then the first clear
    # of the second as that came out.
    order = list(plans)
    if len(order) == 2:
        order = [order[0], order[1], order[0]]
    for k, side in enumerate(order):
        other = hands.get(order[k - 1]) if k else None
        hands[side], report[f"dropped_strokes_{side}"] = _hand_motion(
            plans[side], strokes, wrists[side], fps, hand_size, other
        )
    for side in hands:
        report.update({f"{k}_{side}": v for k, v in fingertip_spacing(hands[side]).items()})
    keys = key_curves(strokes)
    pedals = pedal_curves(performance.pedals)
    curves = [*keys.values(), *pedals.values()] + [
        c for h in hands.values() for c in (h.wrist_location, *h.fingertip_targets.values())
    ]
    start = min((float(c.times[0]) for c in curves), default=0.0)
    end = max((float(c.times[-1]) for c in curves), default=0.0)
    return PerformanceMotion(
        hands,
        keys,
        pedals,
        max(end, performance.duration) + C.SETTLE_TIME,
        start=min(start, 0.0),
        report=report,
        unheld=unheld,
    )


# Why a key rises before its note's end (``PerformanceMotion.unheld``), by the limit that
# set its release in build_motion (0: the key is struck again, motion.timing).
UNHELD_REASONS = (
    "struck again before its end",
    "the hand leaves for a chord too far for the finger to follow",
    "the finger is needed for its next note",
    "out of the finger's reach from the next chord's pose",
)


def _unheld(notes, strokes, why) -> dict[Note, Unheld]:
    """The notes whose key starts rising more than UNHELD_ALLOWANCE before their end."""
    out = {}
    for note, row in zip(notes, strokes.stroke_of):
        hold = float(strokes.hold_end[row])
        if hold < note.end - C.UNHELD_ALLOWANCE and hold < strokes.up[row] - C.MIN_KEY_STEP:
            out[note] = Unheld(UNHELD_REASONS[why[row]], hold)
    return out
