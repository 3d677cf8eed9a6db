"""Hard studies for the hand split, written with the hand a pianist plays each note with.

Each study is a function of a random generator (transposition, tempo, the melody's
notes) returning (pitch, start, end, hand) rows; ``studies(seed)`` makes them all. The
hand split's weights were tuned on seed 0 and checked on seeds 1 and 2 (held out).
"""

import numpy as np

MAJOR = np.array([0, 2, 4, 5, 7, 9, 11])
PROGRESSION = [0, 3, 4, 0, 5, 1, 4, 0]  # the roots of eight bars, as scale steps: I IV V I vi ii V I


def _key_and_beat(rng, transpose, beats, centre=60):
    """(tonic, seconds a beat): the study's key moved by transpose = (lowest, highest + 1)
    semitones from ``centre``, and its tempo within ``beats`` = (shortest, longest)."""
    return centre + int(rng.integers(*transpose)), float(rng.uniform(*beats))


def _degree(tonic, step):
    """Pitch of scale step ``step`` (0 = tonic, may be negative or past 7) of a major key."""
    return int(tonic + 12 * (step // 7) + MAJOR[step % 7])


def _melody(rng, tonic, low, high, n, start_step=0):
    """Scale steps of a singing line: mostly steps, now and then a leap, within [low, high]."""
    steps = [start_step]
    while _degree(tonic, steps[0]) < low:
        steps[0] += 7
    while _degree(tonic, steps[0]) > high:
        steps[0] -= 7
    for _ in range(n - 1):
        move = int(rng.choice([-1, 1, -1, 1, -2, 2, 0, -3, 3, 4, -4]))
        nxt = steps[-1] + move
        if not low <= _degree(tonic, nxt) <= high:
            nxt = steps[-1] - move
        steps.append(nxt)
    return [_degree(tonic, s) for s in steps]


def alberti_over_middle_c(rng):
    """Melody over an Alberti bass that climbs across middle C (the bass up to G4)."""
    tonic, beat = _key_and_beat(rng, (-2, 3), (0.4, 0.6))
    rows = []
    t = 0.0
    chords = [(0, 2, 4), (-4, -2, 0), (-3, -1, 1), (0, 2, 4), (-2, 0, 2), (-6, -4, -2), (-3, -1, 1), (0, 2, 4)]
    melody = _melody(rng, tonic + 12, tonic + 9, tonic + 24, 4 * len(chords), start_step=2)
    for bar, chord in enumerate(chords):
        low, mid, high = (_degree(tonic - 12 * int(bar % 4 == 2), s) for s in chord)
        for i, p in enumerate([low, high, mid, high] * 2):
            rows.append((p, t + i * beat / 2, t + (i + 1) * beat / 2, "L"))
        for i in range(4):
            rows.append((melody[4 * bar + i], t + i * beat, t + (i + 1) * beat, "R"))
        t += 4 * beat
    return rows


def same_register(rng):
    """Both hands within a sixth of middle C: right hand thirds over a left-hand line."""
    tonic, beat = _key_and_beat(rng, (-3, 3), (0.3, 0.5))
    rows = []
    left = _melody(rng, tonic, tonic - 9, tonic + 2, 32)
    for i, p in enumerate(left):
        rows.append((p, i * beat, (i + 1) * beat, "L"))
    for i in range(16):
        top = max(_degree(tonic, 2 + (i % 5)), max(left[2 * i : 2 * i + 2]) + 3)
        rows.append((top, 2 * i * beat, (2 * i + 2) * beat, "R"))
        rows.append((top - 3 - int(top % 12 in (4, 11)), 2 * i * beat, (2 * i + 2) * beat, "R"))
    return rows


def hand_crossing(rng):
    """The left hand crosses over a right-hand figure to play a melody note above it."""
    tonic, beat = _key_and_beat(rng, (-2, 3), (0.25, 0.4))
    rows = []
    t = 0.0
    for bar in range(8):
        root = _degree(tonic, PROGRESSION[bar])
        for i, p in enumerate([root, root + 4, root + 7, root + 4] * 2):
            rows.append((p, t + i * beat / 2, t + (i + 1) * beat / 2, "R"))
        rows.append((root - 12, t, t + beat, "L"))
        rows.append((root + 19 + int(rng.integers(0, 3)), t + 2 * beat, t + 3 * beat, "L"))
        t += 4 * beat
    return rows


def left_hand_leaps(rng):
    """Stride bass: a low bass note, then a chord two octaves up; a melody above."""
    tonic, beat = _key_and_beat(rng, (-3, 3), (0.3, 0.45))
    rows = []
    melody = _melody(rng, tonic + 12, tonic + 5, tonic + 21, 32, start_step=4)
    for bar in range(8):
        root = _degree(tonic, PROGRESSION[bar]) - 12
        t = 4 * bar * beat
        for b in range(4):
            if b % 2 == 0:
                bass = root - 12 - 7 * int(b == 2)
                rows.append((bass, t + b * beat, t + (b + 1) * beat, "L"))
            else:
                for p in (root, root + 4, root + 7):
                    rows.append((p, t + b * beat, t + (b + 0.8) * beat, "L"))
            rows.append((melody[4 * bar + b], t + b * beat, t + (b + 1) * beat, "R"))
    return rows


def right_hand_below_middle_c(rng):
    """A right-hand run down to the G below middle C over a low held left hand."""
    tonic, step = _key_and_beat(rng, (-2, 3), (0.1, 0.15))
    rows = []
    t = 0.0
    for phrase in range(4):
        top = 12 + 2 * (phrase % 2)
        run = [_degree(tonic, top - i) for i in range(16)]
        for i, p in enumerate(run):
            rows.append((p, t + i * step, t + (i + 1) * step, "R"))
        rows.append((_degree(tonic, 0) - 24 + 7 * (phrase % 2), t, t + 16 * step, "L"))
        rows.append((_degree(tonic, 4) - 24 + 7 * (phrase % 2), t, t + 16 * step, "L"))
        t += 16 * step
    return rows


def big_chords(rng):
    """Chords of six to ten notes, the hands meeting near middle C, some in close register."""
    rows = []
    beat = float(rng.uniform(0.6, 1.0))
    for i in range(12):
        root = 48 + int(rng.integers(-5, 6))
        t = i * beat
        spread = i % 3
        if spread == 0:  # octave bass and chord; right hand full chord an octave up
            left = [root - 12, root - 5, root, root + 4]
            right = [root + 12, root + 16, root + 19, root + 24]
        elif spread == 1:  # close: hands nearly touching
            left = [root, root + 4, root + 7, root + 12]
            right = [root + 16, root + 19, root + 24]
        else:  # ten notes, two full hands
            left = [root - 12, root - 8, root - 5, root - 1, root]
            right = [root + 4, root + 7, root + 12, root + 16, root + 19]
        rows += [(p, t, t + beat, "L") for p in left] + [(p, t, t + beat, "R") for p in right]
    return rows


def alternating_hands(rng):
    """Fast runs passed between the hands: the left hand plays a scale's lower octave and
    the right hand goes on up (and back down), then the hands take turns a third apart in
    one register (right hand above, left below)."""
    step = float(rng.uniform(0.06, 0.1))
    tonic = 48 + int(rng.integers(-2, 3))
    rows = []
    t = 0.0
    for _ in range(2):
        for i in list(range(15)) + list(range(13, -1, -1)):
            rows.append((_degree(tonic, i), t, t + step, "L" if i < 7 else "R"))
            t += step
    for i in range(32):
        low = _degree(tonic, 7 + (i // 4) % 4)
        hand = "R" if i % 2 else "L"
        rows.append((low + 4 if hand == "R" else low, t, t + step, hand))
        t += step
    return rows


def repeated_chords_alternating(rng):
    """Toccata: the hands alternate quick chords in neighbouring registers."""
    beat = float(rng.uniform(0.12, 0.2))
    rows = []
    root = 55 + int(rng.integers(-3, 3))
    for i in range(48):
        t = i * beat
        shift = [0, 5, 7, 0][(i // 12) % 4]
        if i % 2 == 0:
            rows += [(root + shift + d, t, t + beat, "R") for d in (5, 9, 12)]
        else:
            rows += [(root + shift + d, t, t + beat, "L") for d in (-7, -3, 0)]
    return rows


def left_melody_under_chords(rng):
    """A tenor melody in the left hand, crossing middle C, under right-hand chords."""
    tonic, beat = _key_and_beat(rng, (-2, 3), (0.4, 0.6))
    rows = []
    melody = _melody(rng, tonic - 12, tonic - 10, tonic + 4, 32, start_step=-3)
    for i, p in enumerate(melody):
        rows.append((p, i * beat, (i + 1) * beat, "L"))
    for bar in range(8):
        t = 4 * bar * beat
        root = _degree(tonic, PROGRESSION[bar]) + 7
        for b in (1, 2, 3):
            rows += [(p, t + b * beat, t + (b + 0.9) * beat, "R") for p in (root, root + 4, root + 7)]
    return rows


STUDIES = {
    f.__name__: f
    for f in (
        alberti_over_middle_c,
        same_register,
        hand_crossing,
        left_hand_leaps,
        right_hand_below_middle_c,
        big_chords,
        alternating_hands,
        repeated_chords_alternating,
        left_melody_under_chords,
    )
}


def studies(seed=0):
    """name -> (pitch, start, end, hand) rows of every study, made with this seed."""
    return {name: f(np.random.default_rng([seed, i])) for i, (name, f) in enumerate(STUDIES.items())}
