"""The project's own exceptions: input the user can fix. The command line reports them as
one line (exit status 2) and the add-on as one error message; any other exception is a bug
and keeps its traceback."""


class PianoAnimError(Exception):
    """Input piano-anim cannot use; the message says why and what to do."""


class MidiImportError(PianoAnimError):
    """A MIDI file that cannot be turned into a piano performance; the message says why."""


class OptionsError(PianoAnimError, ValueError):
    """An option with a value piano-anim cannot use (hand size, frame rate, tempo scale,
    hands or tracks, an output file's extension). A ValueError too, for callers that
    catch those."""


class ScoreImportError(PianoAnimError):
    """A MusicXML score that cannot be turned into a piano performance; the message says why."""
