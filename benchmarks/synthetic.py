"""Shared by the benchmarks: long synthetic two-hand pieces (scales, arpeggios and chords
in turn), the best-of-n timer and where the shared data (MIDI files, fingerings) is."""

import argparse
import time
from pathlib import Path

import mido
import numpy as np

SHARED_DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data"


def piece_arguments(doc, argv=None):
    """The arguments of a benchmark that times a synthetic two-hand piece of ``--notes``
    notes and the MIDI files given."""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("files", nargs="*", help="MIDI files to time besides the synthetic piece")
    ap.add_argument("--notes", type=int, default=2500)
    return ap.parse_args(argv)


def best_of(fn, repeat=3):
    """(fastest of ``repeat`` calls of ``fn`` in seconds, what the last call returned)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def two_hand_piece(n_notes: int, path, ticks_per_beat=480, single_track=False, seed=0):
    """Write a MIDI file of about ``n_notes`` notes (right hand melody, left hand chords)."""
    rng = np.random.default_rng(seed)
    right, left = [], []
    tick = 0
    step = ticks_per_beat // 4
    centre_r, centre_l = 72, 48
    while len(right) + len(left) < n_notes:
        kind = rng.integers(3)
        if kind == 0:  # scale run
            for i in range(8):
                right.append((centre_r + [0, 2, 4, 5, 7, 9, 11, 12][i], tick + i * step, tick + (i + 1) * step))
        elif kind == 1:  # arpeggio
            for i, p in enumerate([0, 4, 7, 12, 16, 12, 7, 4]):
                right.append((centre_r + p - 12, tick + i * step, tick + (i + 1) * step))
        else:  # melody
            for i in range(8):
                right.append((centre_r + int(rng.integers(-5, 6)), tick + i * step, tick + (i + 1) * step))
        for chord_start in (tick, tick + 4 * step):
            root = centre_l + int(rng.choice([0, 5, 7, -3]))
            for p in (root - 12, root - 5, root):
                left.append((p, chord_start, chord_start + 4 * step - 10))
        tick += 8 * step
        centre_r = int(np.clip(centre_r + rng.integers(-3, 4), 62, 84))
        centre_l = int(np.clip(centre_l + rng.integers(-2, 3), 40, 52))
    mid = mido.MidiFile(type=1, ticks_per_beat=ticks_per_beat)
    meta = mido.MidiTrack([mido.MetaMessage("set_tempo", tempo=500000, time=0)])
    mid.tracks.append(meta)
    parts = [("RH", right), ("LH", left)] if not single_track else [("Piano", right + left)]
    for name, spec in parts:
        events = []
        for p, s, e in spec:
            events.append((s, 1, p))
            events.append((e, 0, p))
        events.sort()
        trk = mido.MidiTrack([mido.MetaMessage("track_name", name=name, time=0)])
        now = 0
        for t, on, p in events:
            trk.append(mido.Message("note_on" if on else "note_off", note=p, velocity=80 if on else 0, time=t - now))
            now = t
        mid.tracks.append(trk)
    mid.save(path)
    return len(right) + len(left)
