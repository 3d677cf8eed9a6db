"""Every tunable number of the MIDI import (chords, hands, guards), with its source.

Times in seconds, pitch distances in semitones. The MIDI format's own numbers (drum
channel, piano programs, pedal controllers, default tempo) stay in ``smf``.
"""

# --- Chords ------------------------------------------------------------------------------
# Onsets this close are one chord: the jitter of performed MIDI (estimate). The default of
# ``ImportOptions.chord_tolerance`` (``--chord-tolerance``), carried on the Performance.
CHORD_TOLERANCE = 0.030
# Onsets spread up to this, monotonic in pitch, are a rolled chord (estimate: a quick
# arpeggiando).
ROLL_TOLERANCE = 0.150
# The hand that keeps a key both parts strike is the one playing nearest to it within this
# time (importer.merge_unisons; estimate, about a beat).
UNISON_CONTEXT = 0.5

# --- Automatic hand split (hand_split; costs in units of one semitone of travel) --------
# Estimates, then tuned on part of benchmarks/hand_split_accuracy.py's material (the rest
# held out; docs/tuning-log.md).
COMFORT_SPAN = 5  # a hand covers a five-finger position without stretching
STRETCH_COST = 1.0  # per semitone of stretch beyond it
REACH = 5  # the fingers reach this far from where the hand is without moving it (tuned over 3 to 5; 4 before)
FOLLOW = 0.6  # a hand's new position: this share of its new notes' centre, the rest where it was (tuned 0.4 to 1)
TRAVEL_COST = 0.5  # per semitone of travel beyond REACH (tuned over 0.35 to 1; 1 before)
MAX_SPAN = 14  # one hand holds at most a ninth (an octave for small hands)
MAX_NOTES_PER_HAND = 5
SPAN_PENALTY = 40.0  # per semitone beyond MAX_SPAN: the other hand takes those notes
COUNT_PENALTY = 200.0  # per note beyond five
BUSY_COST = 4.0  # per key held times key struck: a hand holding keys is not free (tuned over 0 to 8)
CROSS_PENALTY = 10.0  # per semitone a hand's new notes lie beyond the other hand's position (tuned over 5 to 40)
HOME = {"L": 48.0, "R": 72.0}  # home registers: C3, C5
HOME_PULL = 0.05  # per note and semitone from home: a weak pull, a tie-breaker (tuned over 0 to 0.05)
# per note played by the other hand than a score's hint (its staff) says: more than any
# travel or stretch, less than a hand's reach (SPAN_PENALTY, COUNT_PENALTY) or a crossing
HINT_COST = 15.0
# per note passing from one hand to the other from an onset group both hands play to the
# next (tuned over 0 to 30)
TEXTURE_COST = 10.0
# per note that takes a quick run (single notes each within RUN_GAP of the last, faster
# than 7 a second) from the hand that played its last two: a pianist keeps a fast figure,
# a trill or a broken chord in one hand, while a slow melody may pass from hand to hand
# (a beginner's pieces). Tuned over 2 to 6 and 0.12 to 0.25 s (docs/tuning-log.md, split21b).
RUN_COST = 3.0
RUN_GAP = 0.14
# A hand's octave right after its last octave costs no stretch (a bass in octaves) where
# every note of the onset group lasts at least OCTAVE_HOLD seconds: quicker octaves
# (Beringer's scales and arpeggios in octaves, 0.125 s) are the two hands' parallel lines.
# Tried over 0.15 to 0.5 s (docs/tuning-log.md, split21c).
OCTAVE_HOLD = 0.2
BEAM = 2  # paths kept into each split of an onset group (1: plain Viterbi)

# --- Guards against absurd files (smf) ----------------------------------------------------
# No real performance strikes this many keys in one tick or holds this many notes in all.
MAX_ONSETS_PER_TICK = 1000
MAX_NOTES = 2_000_000

# --- MusicXML (musicxml, musicxml_import) -------------------------------------------------
# A score's notes carry no velocity: mf until a dynamic says otherwise (MuseScore plays mf at 80).
DEFAULT_VELOCITY = 80
# Velocity of each dynamic mark: MuseScore's playback values (ppp 16 .. fff 126); marks
# beyond those clamp to 1 and 127. The accents (sf, fz...) sound on their own beat only.
DYNAMICS_VELOCITY = {
    "pppppp": 1, "ppppp": 5, "pppp": 10, "ppp": 16, "pp": 33, "p": 49, "mp": 64,
    "mf": 80, "f": 96, "ff": 112, "fff": 126, "ffff": 127, "fffff": 127, "ffffff": 127,
    "n": 1, "pf": 49,
}  # fmt: skip
ACCENT_VELOCITY = {"sf": 112, "sfz": 112, "sffz": 126, "fz": 112, "rf": 96, "rfz": 96, "sfzp": 112}
# An accent then a level: fp sounds f on its beat, then p.
ACCENT_THEN = {"fp": ("f", "p"), "sfp": ("sf", "p"), "sfpp": ("sf", "pp")}
# MusicXML's <sound dynamics="..."> is a percentage of forte, which is velocity 90 (MusicXML spec).
FORTE_VELOCITY = 90
# Grace notes: each lasts this long (a quick acciaccatura, estimate) and never less than
# GRACE_MIN (a key needs about 40 ms to go down and up; estimate, as the motion's key timing);
# one on the beat (no slash) takes at most half its principal.
GRACE_SECONDS = 0.070
GRACE_MIN = 0.040
# An <arpeggiate/> chord is rolled with onsets this far apart (a quick arpeggiando, estimate
# within 30-50 ms), bottom-up unless marked down; at most ROLL_TOLERANCE * 0.9 from its
# first note to its last, so that score.chords still sees one rolled chord.
ARPEGGIO_STEP = 0.035
# Ornaments as a pianist plays them (C. P. E. Bach's Versuch, II.2-II.4; modern practice):
# a trill alternates the note with its upper neighbour from the note, ending on it, about
# TRILL_STEP apart (12 notes a second, a comfortable pianist's trill; estimate within the
# 10-16 reported), measured tremolos at their written subdivision; mordents and turns quick,
# ORNAMENT_STEP a note (estimate, as GRACE_SECONDS), the written note holding the rest. No
# note of an ornament is shorter than ORNAMENT_MIN_STEP (16 a second; fewer notes then).
TRILL_STEP = 1 / 12
ORNAMENT_STEP = 0.070
ORNAMENT_MIN_STEP = 1 / 16
# A <pedal type="change"/>: the pedal rises at the mark and goes down again this much later
# (legato pedalling: down again once the new notes sound; estimate).
PEDAL_CHANGE_GAP = 0.080
# Guards: no score is this big (uncompressed), and a .mxl member may expand at most this much.
MAX_SCORE_BYTES = 256 * 1024 * 1024
MAX_REPEAT_EXPANSION = 50  # measures played at most this many times the measures written

# --- Fixed fingers (fixes) ----------------------------------------------------------------
# A fixed finger's time finds the note of its pitch struck this close to it (s): PIG and
# inspect print onsets to the microsecond, a user reading a piano roll is near enough.
FIX_TOLERANCE = 0.05
