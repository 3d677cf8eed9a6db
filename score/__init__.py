"""The performance as read from a MIDI file or a MusicXML score: notes, hands, chords,
pedals, tempo map.

``load_performance(path)`` is the entry point; everything later in the pipeline consumes
the immutable :class:`Performance` it returns.
"""

from .errors import MidiImportError, OptionsError, PianoAnimError, ScoreImportError
from .model import Chord, Note, Notice, PedalInterval, Performance, TempoChange, TrackInfo

_IMPORTER = ("ImportOptions", "load_performance")


def __getattr__(name):
    # The importer (numpy, mido) loads when first used, so the command line's parser and
    # score.constants stay light.
    if name in _IMPORTER:
        from . import importer

        return getattr(importer, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "Chord",
    "ImportOptions",
    "MidiImportError",
    "Note",
    "Notice",
    "OptionsError",
    "PedalInterval",
    "Performance",
    "PianoAnimError",
    "ScoreImportError",
    "TempoChange",
    "TrackInfo",
    "load_performance",
]
