"""When each key moves: strike, hold, release and rest, per note, in exact seconds.

A key is fully down at its note's onset (the strike ends there) and starts rising half its
release time before the note's end, so it is half way up (where the damper falls back on
the string) as the note ends. A key struck again is held to UNHELD_ALLOWANCE before its
note's end at least; where the time from there to the next onset is too short to rise
fully, rest at the top (for at least one frame) and go down again, it rises part of the
way (REPEAT_RISE, a grand's repetition) and is struck again from there, the rest cut to
the time left and rise and strike faster where needed (to MIN_RISE_TIME and
MIN_STRIKE_TIME): the key is always risen between two strikes. Where a finger must leave sooner, or its hand moves on as
the key rises, the key rises sooner or faster (``release_by``, ``rise_by``); where the
finger reaches its key only after the strike would start, the key starts down later,
faster (``strike_by``).
"""

from dataclasses import dataclass, replace

import numpy as np

from ..posing.arrival import own_hold_end
from . import constants as C


@dataclass(frozen=True)
class KeyStrokes:
    """One row per keystroke (arrays of equal length, sorted by pitch then onset)."""

    pitch: np.ndarray
    velocity: np.ndarray
    strike: np.ndarray  # the key starts going down
    onset: np.ndarray  # fully down (the note's start)
    hold_end: np.ndarray  # starts rising (half its release before the note's end, unless re-struck)
    up: np.ndarray  # at the top of its rise (back at rest where ``rise`` is 1)
    stroke_of: np.ndarray  # for each input note (in the given order): its row here
    # share of its travel the key rises after the hold (less where it is struck again from part-way up)
    rise: np.ndarray

    def __len__(self):
        return len(self.pitch)


# Shares of the press angle at STRIKE_EASE_AT of a strike (the key accelerates to the key bed).
STRIKE_SHARES = np.asarray(C.STRIKE_EASE_AT) ** C.STRIKE_EASE_POWER


def strike_from(strokes: KeyStrokes):
    """Share of the press angle each strike starts from: 0 at rest, more where the key is
    struck again from part-way up (the stroke before on the same key rose less than fully)."""
    out = np.zeros(len(strokes))
    same = strokes.pitch[1:] == strokes.pitch[:-1]
    out[1:][same] = 1.0 - strokes.rise[:-1][same]
    return out


def strike_keys(strokes: KeyStrokes, rows=slice(None)):
    """(m, 2 + len(STRIKE_EASE_AT)) times of the strikes' keys (rows ``rows``, from the
    strike to the onset), and the shares of the press angle the key has then."""
    strike, onset, start = strokes.strike[rows], strokes.onset[rows], strike_from(strokes)[rows]
    u = np.concatenate([[0.0], C.STRIKE_EASE_AT, [1.0]])
    times = strike[:, None] + u * (onset - strike)[:, None]
    share = np.concatenate([[0.0], STRIKE_SHARES, [1.0]])
    return times, start[:, None] + (1.0 - start[:, None]) * share


def strike_time(velocity):
    """Key travel time: shorter for louder notes (constants.STRIKE_TIME_*)."""
    v = np.clip(np.asarray(velocity, float), 1, 127) / 127.0
    return C.STRIKE_TIME_SOFT + (C.STRIKE_TIME_LOUD - C.STRIKE_TIME_SOFT) * v


def key_timing(notes, fps=30.0) -> KeyStrokes:
    """Keystrokes for ``notes`` (score.model.Note), vectorised over all of them."""
    n = len(notes)
    pitch = np.fromiter((x.pitch for x in notes), np.int64, n)
    start = np.fromiter((x.start for x in notes), float, n)
    end = np.fromiter((x.end for x in notes), float, n)
    vel = np.fromiter((x.velocity for x in notes), float, n)
    order = np.lexsort((start, pitch))
    p, s, e, v = pitch[order], start[order], end[order], vel[order]
    # Notes of one key struck (almost) together are one stroke, held to the latest end.
    same = np.zeros(n, bool)
    same[1:] = (p[1:] == p[:-1]) & (s[1:] - s[:-1] < C.SAME_STROKE_INTERVAL)
    row = np.cumsum(~same) - 1
    keep = np.flatnonzero(~same)
    e = np.maximum.reduceat(e, keep) if n else e
    p, s, v = p[keep], s[keep], v[keep]
    stroke_of = np.empty(n, np.int64)
    stroke_of[order] = row

    m = len(p)
    strike = strike_time(v)
    release = np.full(m, C.RELEASE_TIME)
    rest = np.full(m, max(C.MIN_UP_TIME, 1.0 / fps))
    min_hold = np.full(m, C.MIN_HOLD_TIME)
    latest_hold_end = np.full(m, np.inf)
    rise = np.ones(m)
    # Pairs (k, k + 1) on the same key: k rises and k + 1 is struck in the time from the
    # latest hold end at which k still counts as held (UNHELD_ALLOWANCE before its end)
    # to k + 1's onset.
    pair = np.flatnonzero(p[1:] == p[:-1]) if m else np.array([], np.int64)
    nxt = pair + 1
    held_from = np.maximum(e[pair] - C.UNHELD_ALLOWANCE, s[pair] + C.MIN_HOLD_TIME)
    room = s[nxt] - held_from
    # Where the key cannot rise fully, rest and go down again after its own hold end (half
    # way up at the note's end), it rises REPEAT_RISE of its travel (the repetition lever
    # resets there) and is struck again from there, the rest at the top shortened to what
    # is left (to the shortest Blender keeps apart where the notes abut) ...
    own = s[nxt] - own_hold_end(s[pair], e[pair])
    part = pair[release[pair] + rest[pair] + strike[nxt] > own]
    rise[part] = C.REPEAT_RISE
    release[part] *= C.REPEAT_RISE
    strike[part + 1] *= C.REPEAT_RISE
    shortest = max(2 * C.MIN_KEY_STEP, C.KEY_FRAME_GAP / fps)
    rest[pair] = np.clip(room - release[pair] - strike[nxt], shortest, rest[pair])
    # ... and where even that does not fit, rise and strike faster, the share of each above
    # its floor (MIN_RISE_TIME, MIN_STRIKE_TIME) cut alike.
    floor_r = np.minimum(release[pair], C.MIN_RISE_TIME)
    floor_s = np.minimum(strike[nxt], C.MIN_STRIKE_TIME)
    over = release[pair] + strike[nxt] - floor_r - floor_s
    g = np.clip((room - rest[pair] - floor_r - floor_s) / np.maximum(over, 1e-12), 0.0, 1.0)
    release[pair] = floor_r + g * (release[pair] - floor_r)
    strike[nxt] = floor_s + g * (strike[nxt] - floor_s)
    # Notes closer than that (the key cannot be held to its end): the key keeps at least
    # a short hold, and rises, rests and goes down in REPEAT_SQUEEZE of the interval.
    gap = s[nxt] - s[pair]
    min_hold[pair] = np.minimum(min_hold[pair], (1.0 - C.REPEAT_SQUEEZE) * gap)
    f = np.minimum(1.0, (gap - min_hold[pair]) / (release[pair] + rest[pair] + strike[nxt]))
    release[pair] *= f
    rest[pair] *= f
    strike[nxt] *= f
    fits = g > 0.0
    latest_hold_end[pair] = s[nxt] - strike[nxt] - rest[pair] - release[pair]
    # (exactly the latest held end where the times were made to fit it)
    latest_hold_end[pair[fits]] = np.maximum(latest_hold_end[pair[fits]], held_from[fits])
    # half way up at the note's end
    hold_end = np.minimum(np.maximum(e - 0.5 / rise * release, s + min_hold), latest_hold_end)
    return KeyStrokes(p, v, s - strike, s, hold_end, hold_end + release, stroke_of, rise)


def release_by(strokes: KeyStrokes, rows, latest_up) -> KeyStrokes:
    """The strokes with rows ``rows`` back up by ``latest_up`` at the latest (the hand must
    leave for its next chord, or the finger for its next key; the key rises with the
    finger, which rides it up): each starts rising its own release time sooner, never
    before a short hold, and where even that leaves no time it rises faster, in no less
    than MIN_RISE_TIME (a finger that leaves sooner would leave the key rising by itself)."""

    def sooner(hold, up, onset, latest):
        rising = up - hold
        hold = np.minimum(hold, np.maximum(latest - rising, onset + C.MIN_HOLD_TIME))
        return hold, np.minimum(hold + rising, _up_in_time(hold, latest))

    late = latest_up < strokes.up[rows]
    return _rise_fully(_up_by(strokes, rows, latest_up, sooner), rows[late], latest_up[late])


def _rise_fully(strokes: KeyStrokes, rows, latest_up) -> KeyStrokes:
    """The strokes with rows ``rows`` (up by ``latest_up``) that rise part-way to be
    struck again (REPEAT_RISE) but now start rising soon enough to rise fully and rest
    MIN_UP_TIME at the top before the next strike starts: they do, rather than wait
    part-way down with no finger on them, and the next strike goes down from the top
    in its own time (a finger's next stroke is not moved). Each rises at its own speed
    where ``latest_up`` leaves the time, else as fast as it rose part-way."""
    sel = (rows < len(strokes) - 1) & (strokes.rise[rows] < 1.0)
    sel[sel] = strokes.pitch[rows[sel] + 1] == strokes.pitch[rows[sel]]
    rows, latest_up = rows[sel], latest_up[sel]
    hold = strokes.hold_end[rows]
    full = np.clip(latest_up - hold, strokes.up[rows] - hold, C.RELEASE_TIME)
    room = hold + full + C.MIN_UP_TIME <= strokes.strike[rows + 1]
    rows, full = rows[room], full[room]
    rise, up = strokes.rise.copy(), strokes.up.copy()
    rise[rows] = 1.0
    up[rows] = strokes.hold_end[rows] + full
    return replace(strokes, rise=rise, up=up)


def rise_by(strokes: KeyStrokes, rows, latest_up) -> KeyStrokes:
    """The strokes with rows ``rows`` at the top of their rise by ``latest_up`` (the finger
    riding the key up must leave with its hand): each rises faster, in no less than
    MIN_RISE_TIME, held down longer so that it is still half way up when it was (the
    sound ends there), as far as the time allows."""

    def faster(hold, up, _onset, latest):
        new_up = _up_in_time(hold, latest)
        rise = np.clip(2.0 * (new_up - (hold + up) / 2), C.MIN_RISE_TIME, new_up - hold)
        return new_up - rise, new_up

    return _up_by(strokes, rows, latest_up, faster)


def strike_by(strokes: KeyStrokes, rows, earliest) -> KeyStrokes:
    """The strokes with rows ``rows`` starting down no sooner than ``earliest`` (the
    finger is on the key only then): each goes down faster, in the time left to its
    onset, but in no less than MIN_STRIKE_TIME."""
    strike = strokes.strike.copy()
    new = np.minimum(np.maximum(strike[rows], earliest), strokes.onset[rows] - C.MIN_STRIKE_TIME)
    strike[rows] = np.maximum(strike[rows], new)
    return replace(strokes, strike=strike)


def _up_in_time(hold, latest_up):
    """Up by ``latest_up``, but never in less than MIN_RISE_TIME after ``hold``."""
    return np.maximum(latest_up, hold + C.MIN_RISE_TIME)


def _up_by(strokes: KeyStrokes, rows, latest_up, times) -> KeyStrokes:
    """The strokes with rows ``rows`` that would be up later than ``latest_up`` given the
    (hold end, up) times ``times(hold, up, onset, latest_up)`` (arrays over those rows)."""
    hold, up = strokes.hold_end.copy(), strokes.up.copy()
    late = latest_up < up[rows]
    rows, latest_up = rows[late], latest_up[late]
    hold[rows], up[rows] = times(hold[rows], up[rows], strokes.onset[rows], latest_up)
    return replace(strokes, hold_end=hold, up=up)
