"""Wrist motion between key poses (section 6.1, eq. 17) with wrist compensation (6.3).

Between chord i-1 and chord i the wrist follows the minimum-jerk profile from pose i-1 to
pose i and rises on the way, highest in the middle of the transition, by

    lift = V(i) * D(i, i-1) * H(|P_W(t_i) - P_W(t_i-1)|)            (eq. 17)

above the mean of the two poses' heights (eq. 17 prints the sum of the two heights; the
mean is what "raised in the middle of two chords" means). V is linear in chord i's
velocity, D linear in the time the transition has, H the basic height, inversely
proportional to the wrist translation (constants.LIFT_*).

Where a key is held into chord i's onset and pose i cannot reach it, the wrist arrives
only part of the way, or turned (``arrive``, from posing.arrival), and catches up after the
onset, as the paper's crossover does (4.2); compensation is added on top of the path.
Last, the wrist rises where the path would bring the palm nearer the key tops than
posing keeps it at the poses (a hand drawn back off the keys as it goes down passes its
palm's front over them low).
"""

from dataclasses import dataclass

import numpy as np

from ..posing.arrival import pose_distance
from ..posing.constants import PALM_CLEARANCE
from . import constants as C
from .compensation import compensation_keys
from .model import gradual, interp_rows
from .reaching import MINIMUM_JERK_PEAK, lift_profile, minimum_jerk, window_samples


@dataclass(frozen=True)
class WristPath:
    times: np.ndarray  # (n,) strictly increasing
    location: np.ndarray  # (n, 3)
    rotation: np.ndarray  # (n, 3)
    leave: np.ndarray  # per chord: when the wrist starts moving on to the next chord (or aside)
    at_ease: np.ndarray  # per chord: when it would leave at ease (LEAP_SPEED), at most ``leave``
    away_times: np.ndarray | None = None  # the idle hand's move aside alone (``idle_away``), (k,)
    away: np.ndarray | None = None  # (k, 3)
    arrive_location: np.ndarray | None = None  # (n - 1, 3) where the wrist is at each chord's onset after the first

    def away_at(self, t):
        """(len(t), 3): how far the idle hand is moved aside at times t."""
        if self.away_times is None:
            return np.zeros((len(t), 3))
        return np.column_stack([np.interp(t, self.away_times, self.away[:, d]) for d in range(3)])


def eq17_lift(velocity, duration, translation):
    v = C.LIFT_VELOCITY_FLOOR + (1.0 - C.LIFT_VELOCITY_FLOOR) * np.clip(velocity, 0, 127) / 127.0
    d = np.clip(duration / C.LIFT_FULL_DURATION, 0.0, 1.0)
    h = C.LIFT_BASE_HEIGHT / (1.0 + translation / C.LIFT_TRANSLATION_SCALE)
    return v * d * h


def transition_segments(duration, fps):
    lo, hi = C.TRANSITION_KEYS
    return np.clip(np.ceil(duration * fps / C.TRANSITION_FRAMES_PER_KEY), lo, hi).astype(np.int64)


def dedupe(times, *arrays):
    """Sort keys by time (stable) and drop those within MIN_KEY_STEP of the one kept before."""
    order = np.argsort(times, kind="stable")
    t = times[order]
    keep = np.ones(len(t), bool)
    # A key within MIN_KEY_STEP after the one before it is the same moment: drop it (the
    # kept keys are then at least MIN_KEY_STEP apart).
    keep[1:] = np.diff(t) >= C.MIN_KEY_STEP
    return (t[keep],) + tuple(a[order][keep] for a in arrays)


def _arrivals(onset, location, rotation, arrive_loc, arrive_rot, free_until, latest, fps, aside):
    """Where the wrist is at each chord's onset (``arrive_loc`` / ``arrive_rot`` (n - 1, 3)
    from the second on, see ``wrist_path``) and where it sets off from for the next: its
    pose, after catching up in the chord's hold, in up to CATCH_UP_MAX but no quicker than a
    transition of that size, by ``latest`` (n,) (see ``wrist_path``); elsewhere from where
    it arrived (the pose is not reached), except into a chord the hand moves aside after
    (``aside``, (n,) bool): that move starts from the pose, so the wrist arrives there.
    Returns (arrive loc, rot (n, 3); depart loc, rot (n - 1, 3); the catch-ups' keys
    (times, loc, rot); per chord the time its hold must last to (-inf: as it was))."""
    n = len(onset)
    arrive_loc, arrive_rot = np.vstack([location[:1], arrive_loc]), np.vstack([rotation[:1], arrive_rot])
    short = (arrive_loc != location).any(1) | (arrive_rot != rotation).any(1)
    rest = pose_distance(arrive_loc, arrive_rot, location, rotation)
    catch = np.maximum(np.minimum(free_until - onset, C.CATCH_UP_MAX), C.MIN_TRANSITION_TIME + rest / C.LEAP_SPEED)
    room = onset + catch <= latest
    at_pose = short & ~room & aside
    arrive_loc[at_pose], arrive_rot[at_pose] = location[at_pose], rotation[at_pose]
    short &= ~at_pose
    c = np.flatnonzero(short & room)
    held_until = np.full(n, -np.inf)
    held_until[c] = onset[c] + catch[c]
    stay = short & ~room
    depart_loc = np.where(stay[:, None], arrive_loc, location)[:-1]
    depart_rot = np.where(stay[:, None], arrive_rot, rotation)[:-1]
    tc, tau, w = window_samples(onset[c], held_until[c], transition_segments(catch[c], fps))
    s = minimum_jerk(tau)[:, None]
    cloc = arrive_loc[c][w] + s * (location - arrive_loc)[c][w]
    crot = arrive_rot[c][w] + s * (rotation - arrive_rot)[c][w]
    return arrive_loc, arrive_rot, depart_loc, depart_rot, (tc, cloc, crot), held_until


def _with_compensation(times, loc, rot, onset, free_until, velocity, scale=None):
    """The wrist keys with compensation (compensation_keys) added: a vertical offset in
    the holds between arriving at a chord and leaving it, on top of whatever the wrist
    does there (a catch-up), 0 outside them."""
    ct, ci, dz = compensation_keys(onset, free_until, velocity, scale)
    if not len(ct):
        return times, loc, rot
    starts = onset[np.unique(ci)]
    zt, zv = dedupe(np.concatenate([starts, ct]), np.concatenate([np.zeros(len(starts)), dz]))
    at = np.union1d(times, zt)
    loc, rot = interp_rows(at, times, loc), interp_rows(at, times, rot)
    loc[:, 2] += np.interp(at, zt, zv)
    return dedupe(at, loc, rot)


def _palm_above_keys(times, loc, rot, onset, posed, palm, fps):
    """The wrist keys raised where the palm (``palm``, see ``wrist_path``; looked at every
    PALM_STEP, the path straight between its keys) would come nearer the key tops than
    PALM_CLEARANCE, or than the poses either side leave it (``posed``, (n,): a wide
    stretch may need the hand flat), the raise coming and going at PALM_RISE_SPEED and
    keyed PALM_KEYS times a frame (each key the most it needs either side, so the path
    straight between keys is raised enough: denser keys only let the free fingertips,
    kept in reach of the wrist at its keys, follow it more closely)."""
    grid = np.union1d(times, np.arange(times[0], times[-1], C.PALM_STEP))
    gl, gr = interp_rows(grid, times, loc), interp_rows(grid, times, rot)
    k = np.clip(np.searchsorted(onset, grid, side="right") - 1, 0, len(onset) - 1)
    floor = np.minimum(np.minimum(posed[k], posed[np.minimum(k + 1, len(onset) - 1)]), PALM_CLEARANCE)
    need = np.maximum(floor - palm(gl, gr), 0.0)
    if not need.any():
        return times, loc, rot
    rise = gradual(grid, need, C.PALM_RISE_SPEED)
    keys = np.append(np.arange(times[0], times[-1], 1.0 / (fps * C.PALM_KEYS)), times[-1])
    block = np.maximum.reduceat(rise, np.searchsorted(grid, keys[:-1]))  # over [key, next key)
    lift = np.maximum(np.append(block, 0.0), np.insert(block, 0, 0.0))
    up = lift > 0
    up[1:] |= up[:-1].copy()
    up[:-1] |= lift[1:] > 0
    at = np.union1d(times, keys[up])
    loc, rot = interp_rows(at, times, loc), interp_rows(at, times, rot)
    loc[:, 2] += np.interp(at, keys, lift)
    return dedupe(at, loc, rot)


def wrist_path(
    onset,
    last_onset,
    release,
    approach,
    velocity,
    location,
    rotation,
    fps,
    idle_away=(0.0, 0.0, 0.0),
    arrive=None,
    compensation=None,
    hold_until=None,
    palm=None,
) -> WristPath:
    """Per chord (arrays over the hand's chords in time order): ``onset`` (first note),
    ``last_onset`` (last note of a rolled chord), ``release`` (when its keys start rising),
    ``approach`` (how long before the onset the fingers start their approach),
    ``velocity`` (mean), ``location`` / ``rotation`` (n, 3) from the key poses.
    ``idle_away``: where a hand with IDLE_TIME between its keys' release and its next
    chord goes meanwhile, relative to its pose (up and away from the other hand's side),
    so the other hand can play there; it sets off for the next chord from there.
    ``arrive`` (location, rotation), (n - 1, 3) each: where the wrist is at chord i + 1's
    onset (default: at its pose); it covers the rest to the pose in that chord's hold,
    where there is room for it. ``compensation``: (n,) the share of the wrist's
    compensation per chord (default all of it; legato.compensation_room). ``hold_until``:
    (n - 1,) per chord, keys down until then that the hand must not leave before they
    rise (legato.keys_to_wait_for; -inf: none). ``palm``: wrist locations, rotations
    (k, 3) -> how far (m) the palm is above the key tops under it (legato.palm_height):
    the path then keeps it above them (``_palm_above_keys``)."""
    n = len(onset)
    nxt = onset[1:]
    step = location[1:] - location[:-1]
    away = np.asarray(idle_away, float)
    moves_aside = bool(away.any())
    # Leave a chord once its keys are released, but early enough to reach the next one at
    # ease; where that would take the hand off keys still down in a detached chord (up
    # before the next onset), or off keys ``hold_until`` names, not before they rise, the
    # move as late and fast as a pianist's leap, as far as the next onset allows (other
    # legato chords leave at ease: the wrist stops short of the next pose there instead,
    # posing.arrival).
    dist = np.linalg.norm(step, axis=1)
    lead = approach[1:] + C.MIN_TRANSITION_TIME + dist / C.LEAP_SPEED
    leave = np.maximum(last_onset[:-1], np.minimum(release[:-1], nxt - lead))
    ease = leave.copy()
    latest = nxt - C.FAST_TRANSITION_TIME - dist / C.FAST_LEAP_SPEED
    wait = np.where(release[:-1] < nxt - C.LEGATO_OVERLAP, release[:-1], -np.inf)
    if hold_until is not None:  # (where that holds them to their end)
        wait = np.maximum(wait, np.where(hold_until <= latest + C.UNHELD_ALLOWANCE, hold_until, -np.inf))
    late = np.minimum(wait, latest)
    if hold_until is not None:
        # elsewhere as long as such a leap allows, with the swing of the pads by the turn
        # in its way (waiting to the last moment turned the hand too fast), and no later
        # than leaves the turn's minimum-jerk peak within LEAP_TURN_SPEED
        swing = pose_distance(location[:-1], rotation[:-1], location[1:], rotation[1:])
        turn_time = MINIMUM_JERK_PEAK * np.linalg.norm(rotation[1:] - rotation[:-1], axis=1) / C.LEAP_TURN_SPEED
        by = np.minimum(nxt - C.FAST_TRANSITION_TIME - swing / C.FAST_LEAP_SPEED, nxt - turn_time)
        late = np.maximum(late, np.minimum(hold_until, by))
    leave = np.maximum(leave, late)
    leave = np.minimum(leave, nxt - C.MIN_KEY_STEP)
    # An idle hand sets off from aside for its next chord, as late as it can.
    idle = np.flatnonzero(nxt - release[:-1] >= C.IDLE_TIME) if moves_aside else np.zeros(0, np.int64)
    off = np.zeros((n - 1, 3))  # where each transition starts from, relative to its pose
    off[idle] = away
    leave[idle] = nxt[idle] - np.maximum(lead[idle], C.IDLE_MOVE)
    aside = np.append(idle, n - 1) if moves_aside else idle
    go = release[aside] + C.IDLE_SETTLE
    free_until = np.append(leave, np.inf)
    free_until[aside] = go
    at_loc, at_rot = (location[1:], rotation[1:]) if arrive is None else map(np.asarray, arrive)
    # A catch-up may lengthen a hold up to the shortest transition into the next chord,
    # but not before a leap (a step beyond what the hand covers in that time): there it
    # would set the hand off late, and the other hand, leaving on time, overtook it
    # (B-flat melodic minor, both hands leaping two octaves up after a crossing); nor
    # past the move aside after a chord (which sets off from the pose).
    leap = np.linalg.norm(step, axis=1) > C.MIN_TRANSITION_TIME * C.LEAP_SPEED
    goes_aside = np.isin(np.arange(n), aside)
    latest = np.append(np.where(leap, free_until[:-1], nxt - C.MIN_TRANSITION_TIME), np.inf)
    latest[goes_aside] = free_until[goes_aside]
    arrive_loc, arrive_rot, depart_loc, depart_rot, catch, held_until = _arrivals(
        onset, location, rotation, at_loc, at_rot, free_until, latest, fps, goes_aside
    )
    free_until = np.maximum(free_until, held_until)
    leave = np.minimum(np.maximum(leave, held_until[:-1]), nxt - C.MIN_KEY_STEP)
    move = arrive_loc[1:] - depart_loc
    duration = nxt - leave
    lift = eq17_lift(velocity[1:], duration, np.linalg.norm(move - off, axis=1))
    # no rise off keys held into the next onset (legato): a held finger cannot follow it
    lift = np.where(release[:-1] >= nxt - C.LEGATO_OVERLAP, 0.0, lift)
    t, tau, w = window_samples(leave, nxt, transition_segments(duration, fps))
    s = minimum_jerk(tau)[:, None]
    up = lift[w] * lift_profile(tau)
    back = (1 - s) * off[w]
    loc = depart_loc[w] + s * move[w] + back
    loc[:, 2] += up
    rot = depart_rot[w] + s * (arrive_rot[1:] - depart_rot)[w]
    # Moves aside: (start, chord, offset from, offset to), each IDLE_MOVE long. After the
    # keys of an idle chord are up and its fingers off them, after the last chord too,
    # and from aside to the first chord if that comes late.
    m_start, m_len, m_chord = go, np.full(len(aside), C.IDLE_MOVE), aside
    m_from, m_to = np.zeros((len(aside), 3)), np.tile(away, (len(aside), 1))
    if moves_aside and onset[0] >= C.IDLE_TIME:
        arrive = max(approach[0] + C.MIN_TRANSITION_TIME, C.IDLE_MOVE)
        m_start, m_len = np.append(onset[0] - arrive, m_start), np.append(arrive, m_len)
        m_chord = np.append(0, m_chord)
        m_from, m_to = np.vstack([away, m_from]), np.vstack([np.zeros(3), m_to])
    ta, taua, wa = window_samples(m_start, m_start + m_len, transition_segments(m_len, fps))
    sa = m_from[wa] + minimum_jerk(taua)[:, None] * (m_to - m_from)[wa]
    tc, cloc, crot = catch
    times = np.concatenate([onset[:1], t, tc, ta])
    loc = np.concatenate([location[:1], loc, cloc, location[m_chord[wa]] + sa])
    rot = np.concatenate([rotation[:1], rot, crot, rotation[m_chord[wa]]])
    times, loc, rot = dedupe(times, loc, rot)
    times, loc, rot = _with_compensation(times, loc, rot, onset, free_until, velocity, compensation)
    if palm is not None:
        times, loc, rot = _palm_above_keys(times, loc, rot, onset, palm(location, rotation), palm, fps)
    from_aside = np.isin(w, idle)
    away_t, away_v = dedupe(np.concatenate([ta, t[from_aside]]), np.concatenate([sa, back[from_aside]]))
    if not len(away_t):
        away_t, away_v = None, None
    at_ease = np.minimum(np.append(ease, np.inf), free_until)
    at_ease[aside] = free_until[aside]
    return WristPath(times, loc, rot, free_until, at_ease, away_t, away_v, arrive_loc[1:])
