"""A tempo map: ticks to seconds through every tempo change (MIDI's and MusicXML's)."""

import numpy as np

from .model import TempoChange

DEFAULT_TEMPO = 500_000  # us per beat (quarter note): 120 bpm when a file sets none (SMF and MusicXML)


def tempo_map(tempo_events, ticks_per_beat):
    """Tempo segments (tick, seconds at tick, tempo) and a tick -> seconds converter, from
    (tick, microseconds per beat) events."""
    by_tick = {}
    for tick, tempo in sorted(tempo_events, key=lambda e: e[0]):
        by_tick[tick] = tempo  # several at one tick: the last one read wins
    if 0 not in by_tick:
        by_tick[0] = DEFAULT_TEMPO
    ticks = np.array(sorted(by_tick), dtype=np.int64)
    tempos = np.array([by_tick[t] for t in ticks], dtype=np.float64)
    sec_per_tick = tempos / (1e6 * ticks_per_beat)
    seconds = np.concatenate([[0.0], np.cumsum(np.diff(ticks) * sec_per_tick[:-1])])
    changes = tuple(TempoChange(int(t), float(s), int(q)) for t, s, q in zip(ticks, seconds, tempos))

    def to_seconds(tick_array):
        tick_array = np.asarray(tick_array, dtype=np.int64)
        seg = np.searchsorted(ticks, tick_array, side="right") - 1
        return seconds[seg] + (tick_array - ticks[seg]) * sec_per_tick[seg]

    return changes, to_seconds
