"""Write tests/data/studies/*.mid: short hard studies of our own, fast and slow, for the
evaluator (scripts/evaluate_performance.py --studies; --all includes them).

    .venv/bin/python scripts/make_studies.py [OUT_DIR]

Each study names its hand tracks "Right" and "Left" and is written at its own tempo:
sixteenth runs both hands at 168 bpm; repeated notes and chords; trills; broken octaves;
four-octave arpeggios; a legato melody over a held bass; chords with leaps (a stride
bass); and a Presto etude (sixteenth-note figuration in the right hand over the left's
chords and octaves, about 30 s, after the manner of Chopin's Op. 10 No. 4). Written from
code, so the files are the same every time.
"""

import sys
from pathlib import Path

import mido

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from midi_builder import track, write  # the tests' MIDI writer

OUT = Path(__file__).resolve().parent.parent / "tests" / "data" / "studies"
TPB = 480
S16 = TPB // 4  # a sixteenth, in ticks

MAJOR = (0, 2, 4, 5, 7, 9, 11)
HARMONIC_MINOR = (0, 2, 3, 5, 7, 8, 11)


def degree(tonic, mode, d):
    """MIDI pitch of scale degree ``d`` (0 = the tonic, negative below) of ``tonic``'s scale."""
    octave, step = divmod(d, 7)
    return tonic + 12 * octave + mode[step]


class Study:
    """Notes of two hands, in ticks: ``add(hand, pitch, start, length)``."""

    def __init__(self, bpm):
        self.bpm = bpm
        self.notes = {"Right": [], "Left": []}

    def add(self, hand, pitch, start, length, velocity=80):
        self.notes[hand].append((int(pitch), int(start), int(start + length), velocity))

    def write(self, path):
        tempo = track([(0, "set_tempo", {"tempo": mido.bpm2tempo(self.bpm)})])
        hands = []
        for channel, (name, notes) in enumerate(self.notes.items()):
            events = [(e, "note_off", {"note": p, "channel": channel}) for p, _, e, _ in notes]
            events += [(s, "note_on", {"note": p, "velocity": v, "channel": channel}) for p, s, _, v in notes]
            hands.append(track(events, name))  # stable by tick: a key's note-off before its next note-on
        write(path, [tempo, *hands], ticks_per_beat=TPB)


def sixteenth_runs():
    """C major, D major and A harmonic minor scales over two octaves up and down, both
    hands two octaves apart, in sixteenths at 168 bpm; then in contrary motion."""
    st = Study(168)
    t = 0
    for tonic, mode in ((60, MAJOR), (62, MAJOR), (57, HARMONIC_MINOR)):
        run = list(range(15)) + list(range(13, -1, -1))
        for i, d in enumerate(run):
            st.add("Right", degree(tonic, mode, d), t + i * S16, S16 - 10)
            st.add("Left", degree(tonic - 24, mode, d), t + i * S16, S16 - 10)
        t += (len(run) + 4) * S16
    run = list(range(15)) + list(range(13, -1, -1))
    for i, d in enumerate(run):
        st.add("Right", degree(60, MAJOR, d), t + i * S16, S16 - 10)
        st.add("Left", degree(48, MAJOR, -d), t + i * S16, S16 - 10)
    return st


def repeated_notes():
    """Each note struck four times in sixteenths at 132 bpm, up a scale (right), and
    repeated three-note chords in eighths (left); then repeated octaves in both hands."""
    st = Study(132)
    t = 0
    for k in range(8):
        for i in range(4):
            st.add("Right", degree(72, MAJOR, k), t + (4 * k + i) * S16, S16 - 20)
        chord = [degree(48, MAJOR, k + j) for j in (0, 2, 4)]
        for i in range(2):
            for p in chord:
                st.add("Left", p, t + (4 * k + 2 * i) * S16, 2 * S16 - 30)
    t += 36 * S16
    for k, root in enumerate((60, 62, 64, 65)):
        for i in range(6):
            for p in (root, root + 12):
                st.add("Right", p, t + (6 * k + i) * S16, S16 - 20)
            for p in (root - 24, root - 12):
                st.add("Left", p, t + (6 * k + i) * S16, S16 - 20)
    return st


def trills():
    """Trills in thirty-seconds at 100 bpm (13 notes a second): the right hand on C5-D5,
    E5-F5 and A5-B5, the left on C3-D3 and G2-A2, each for two beats, then both at once."""
    st = Study(100)
    s32 = S16 // 2
    t = 0
    for hand, (a, b) in (("Right", (72, 74)), ("Right", (76, 77)), ("Right", (81, 83)), ("Left", (48, 50))):
        for i in range(16):
            st.add(hand, a if i % 2 == 0 else b, t + i * s32, s32 - 5)
        t += 20 * s32
    for i in range(24):
        st.add("Right", 79 if i % 2 == 0 else 81, t + i * s32, s32 - 5)
        st.add("Left", 43 if i % 2 == 0 else 45, t + i * s32, s32 - 5)
    return st


def broken_octaves():
    """Broken octaves (the lower note, then the upper) in sixteenths at 144 bpm up and down
    a C major scale over an octave and a half, both hands, the left two octaves below."""
    st = Study(144)
    path = list(range(11)) + list(range(9, -1, -1))
    for i, d in enumerate(path):
        for j in range(2):
            start = (2 * i + j) * S16
            st.add("Right", degree(60, MAJOR, d) + 12 * j, start, S16 - 10)
            st.add("Left", degree(36, MAJOR, d) + 12 * j, start, S16 - 10)
    return st


def arpeggios():
    """Four-octave arpeggios of C major, A minor and G7 in sixteenths at 152 bpm, up and
    down, the hands two octaves apart."""
    st = Study(152)
    t = 0
    for root, shape in ((48, (0, 4, 7)), (45, (0, 3, 7)), (43, (0, 4, 7, 10))):
        up = [root + 12 * o + s for o in range(4) for s in shape] + [root + 48]
        run = up + up[-2::-1]
        for i, p in enumerate(run):
            st.add("Right", p + 12, t + i * S16, S16 - 10)
            st.add("Left", p - 12, t + i * S16, S16 - 10)
        t += (len(run) + 4) * S16
    return st


def legato_melody():
    """A legato melody in the right hand (each note held 20 ticks into the next) over the
    left hand's bass held for a bar under an inner voice in quarters within the octave
    above it (the bass under the fifth finger, the inner voice under the others), 72 bpm."""
    st = Study(72)
    melody = [(76, 2), (74, 1), (72, 1), (71, 2), (72, 2), (74, 1), (76, 1), (77, 1), (79, 1), (81, 3), (79, 1)]
    melody += [(77, 2), (76, 1), (74, 1), (72, 4)]
    t = 0
    for p, beats in melody:
        st.add("Right", p, t, beats * TPB + 20)
        t += beats * TPB
    bars = [(48, (52, 55, 60)), (43, (50, 53, 55)), (41, (45, 48, 53)), (43, (47, 50, 53)), (48, (52, 55, 60))]
    for k, (bass, inner) in enumerate(bars):
        st.add("Left", bass, 4 * k * TPB, 4 * TPB - 10)
        for i, p in enumerate(inner + inner[1:2]):
            st.add("Left", p, (4 * k + i) * TPB, TPB - 20)
    return st


def chord_leaps():
    """A stride bass (a low octave, short, then a chord two octaves up) in eighths at 112
    bpm under right-hand chords leaping by an octave each beat, held for half the beat: a
    pianist's articulation, with the time to leap."""
    st = Study(112)
    e8 = TPB // 2
    for k, (root, third, fifth) in enumerate(((36, 40, 43), (41, 45, 48), (43, 47, 50), (36, 40, 43)) * 2):
        for beat in range(2):
            t = (2 * k + beat) * TPB
            for p in (root, root + 12) if beat == 0 else (root - 5, root + 7):
                st.add("Left", p, t, e8 // 2)
            for p in (root + 24, third + 24, fifth + 24):
                st.add("Left", p, t + e8, e8 // 2)
            for p in (root + 36, third + 36, fifth + 36, root + 48):
                st.add("Right", p + 12 * beat, t, TPB // 2)
    return st


def presto_etude(tonic=57):
    """A Presto etude of about 30 s at 168 bpm in A minor (``tonic``; Chopin's Op. 10
    No. 4 is in C# minor): the right hand in continuous sixteenths, four to a beat (up a
    broken chord and back through its passing notes, now over two octaves, now turning at
    the top), the left hand on the beats (octaves on the first beat, chords on the others)."""
    st = Study(168)
    # a bar's harmony: (bass below the tonic, chord degrees of the harmonic minor scale)
    i, iii, iv, v, vi = (-24, (0, 2, 4)), (-21, (2, 4, 6)), (-19, (3, 5, 7)), (-17, (4, 6, 8)), (-16, (5, 7, 9))
    v7 = (-17, (4, 6, 8, 10))
    bars = [i, i, iv, v, i, vi, iv, v7] * 2 + [iii, vi, iv, v, v7, i]
    t = 0
    for k, (below, chord) in enumerate(bars):
        bass = tonic + below
        tones = [degree(tonic, HARMONIC_MINOR, d) for d in chord]
        if k % 2 == 0:  # up two octaves of chord tones, back down by step
            up = [p + 12 * o for o in range(2) for p in tones[:3]] + [tones[0] + 24]
            figure = up + [up[-1] - s for s in (1, 3, 5, 7, 8, 10, 12, 13, 15)]
        else:  # turning figures around the top of the chord
            top = tones[0] + 12
            figure = [top, top + 2, top + 3, top + 2] * 2 + [top + 7, top + 5, top + 3, top + 2] * 2
        for j, p in enumerate(figure[:16]):
            st.add("Right", p, t + j * S16, S16 - 8, 70 + 8 * (j % 4 == 0))
        for beat in range(4):
            bt = t + beat * TPB
            if beat == 0:  # the bass octave short (a pianist holds it with the pedal)
                for p in (bass, bass + 12):
                    st.add("Left", p, bt, TPB // 2, 85)
            else:
                for p in [degree(tonic - 12, HARMONIC_MINOR, d) for d in chord[:3]]:
                    st.add("Left", p, bt, TPB // 2, 75)
        t += 16 * S16
    st.add("Right", tonic + 12, t, 2 * TPB)
    for p in (tonic - 24, tonic - 12):
        st.add("Left", p, t, 2 * TPB)
    return st


STUDIES = {
    "sixteenth_runs": sixteenth_runs,
    "repeated_notes": repeated_notes,
    "trills": trills,
    "broken_octaves": broken_octaves,
    "arpeggios": arpeggios,
    "legato_melody": legato_melody,
    "chord_leaps": chord_leaps,
    "presto_etude": presto_etude,
}


def main(out=OUT):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for name, make in STUDIES.items():
        path = out / f"{name}.mid"
        make().write(path)
        print(path)


if __name__ == "__main__":
    main(*sys.argv[1:])
