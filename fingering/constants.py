"""Every tunable number of the fingering stage (Zhu et al. 2012, section 3), with its source.

The paper gives the terms of its costs (eqs. 1 and 2) but not their values ("set based on
the piano player's experience"). The weights marked "tuned" were set on the whole
Beringer & Dunhill corpus (category match rates, not single files) and the shared MIDI
files, keeping every term; docs/tuning-log.md says what was tried. Costs are in the
units of the pose cost C(a, b): one per white key beyond the relaxed range. Times in
seconds, distances in white-key widths (hand units, see ``trellis``).
"""

# --- Pose cost C(a, b) (eq. 1, figure 3) -------------------------------------------------
# Slopes per white key outside the relaxed and the comfortable range: the paper gives
# only the shape; beyond "comfortable" the hand strains (Parncutt et al. 1997's stretch
# rule), so the slope steepens there. Tuned with the edge weights.
RELAXED_TO_COMFORTABLE_SLOPE = 1.0
BEYOND_COMFORTABLE_SLOPE = 1.5
# Beyond the practical maximum: large but finite, so a plan always exists and such a span
# is counted and reported instead of hidden.
UNPLAYABLE = 1.0e4
# Fingers held together lie best as in the five-finger position, a white key apart each
# (C E G: 1 3 5 in the right hand and 5 3 1 in the left, not 1 2 4 within the same relaxed
# ranges): per white key that two neighbouring fingers of a chord lie off it. Teachers'
# triad fingerings (root position 1-3-5 / 5-3-1, first inversion 1-2-5 / 5-3-1, second
# 1-3-5 / 5-2-1); tuned.
CHORD_SHAPE = 1.5
# Key colour (Parncutt et al. 1997, rules 9 and 11): the short thumb reaches a black key
# only by pushing the hand in (1 point, 2 more per white neighbour); the little finger is
# short too. Tuned.
THUMB_ON_BLACK = 4.0
THUMB_ON_BLACK_BESIDE_WHITE = 8.0  # per white key a step away in a line: about a thumb passage
FIFTH_ON_BLACK = 2.66

# --- Edge cost (eq. 2) -------------------------------------------------------------------
REUSE_COST = 10.64  # C_f: a finger plays a different key than in the previous chord (tuned)
# A comfortable lift-and-move of a finger takes about a quaver at a moderate tempo: an
# unhurried key-to-key movement, twice the 0.14 s of pianists' fastest repeated taps
# (Aoki, Furuya and Kinoshita 2005, see assets.finger_spans.FINGER_REPOSITION_S).
LIFT_AND_MOVE_S = 0.3
# Faster than that the same finger on two keys is a fault in a legato line (a teacher takes
# a neighbouring finger or passes the thumb): C_f is multiplied by
# 1 + REUSE_HASTE * (1 - gap / LIFT_AND_MOVE_S), save for a slide off a black key and a
# leap (trellis._hurry_exempt). Tuned on the shared MIDI files.
REUSE_HASTE = 6.0
# A step between two fingers beyond their practical span by key centres but within it in
# semitones (Parncutt et al. 1997 give spans in semitones: E-G-sharp from 3 to 4 in a
# dominant seventh's arpeggio) is a stretch, costing this on top of the span. Tuned on
# the Beringer book.
STRETCH_WITHIN_SEMITONES = 4.0
# C_c per thumb passage (Parncutt et al. 1997, rule 12), growing linearly with the fingers
# between the thumb and the crossing finger (the paper). Tuned.
CROSS_COST = 4.5
CROSS_PER_FINGER = 0.294
CROSS_WIDER = 2.25  # the thumb passes most easily under a semitone (E-F, B-C; rule 12)
CROSS_SAME_LEVEL = 8.0  # both keys white (or both black): no black key to pass under (rule 12)
JUMP_COST = 19.95  # fingers out of order that no thumb passage explains: the hand lifts (tuned)
TRAVEL_PER_KEY = 0.177  # C_r: per white key each of the five fingertips travels (tuned)
TRANSITION_SPAN_WEIGHT = 0.75  # span from the finger that just played to the one playing now (tuned)
# C_keep, per key struck again in the next chord by another finger than the one that played
# or held it: a repeated note or chord keeps its fingering (teachers' rule; fast repeats
# taken 3-2-1 are the score's choice, not the planner's). A little more than C_f, below a
# reuse plus a passage. Tuned on the shared MIDI files (docs/tuning-log.md: with C_cut,
# below 15 a repeated note in Pachelbel's canon changes finger to spare the next note's).
KEEP_FINGER_COST = 15.0
# Next to the little finger the ring finger takes a third and the middle finger a fourth or
# more, in broken chords and arpeggios (C E G C: 1 2 3 5; E G C E: 1 2 4 5). Pedagogy; tuned.
RING_BY_LITTLE = 1.0
# The thumb passes under the ring finger after a third and under the middle finger after
# a fourth or more (C E G C: 1 2 3 1, E G C E: 1 2 4 1), as the broken chord puts them by
# the little finger: an arpeggio is fingered as its broken chord, the thumb passing to
# where the little finger would play ("broken chord fingerings are the basis for all
# arpeggios", "a third with 4-5 and a fourth with 3-5", musicandhealth.co.uk/scales_examples;
# every 1 2 X group of Beringer & Dunhill's arpeggios). Per passage of the ring finger a
# fourth or more (the middle finger on a third is left to the spans); tuned on the book.
THUMB_PASSAGE_SHAPE = 2.0
# An onset this much later than the one before it came (a longer note, a rest) leaves the
# hand time: the lifting and moving costs (C_f but its haste, C_c, jumps, C_r) shrink by
# prev. gap / this gap (C_keep does not: a key struck again keeps its finger).
# Tuned.
BREATH_RATIO = 1.5
# A note that outlasts the next onset by less than this is legato overlap of performed
# MIDI, not a held key (estimate).
HOLD_MARGIN_S = 0.08

# --- Notes held to their end (issue 17) ----------------------------------------------
# A key may start rising this long before its note's end and still count as held (issue
# 17's measure; motion.constants.UNHELD_ALLOWANCE).
HOLD_ALLOWANCE_S = 0.05
# A key starts rising this long before the onset of its finger's next note on another key:
# the finger rides it up (motion.constants.RELEASE_TIME, 60 ms), is free of it for a moment
# (MIN_FREE_TIME, 20 ms) and strikes the next key from its top (25-45 ms by velocity,
# STRIKE_TIME_*; 32 ms at velocity 80): motion.timing.release_by. Measured in motion's
# unheld notes: 112 ms before the end for a note whose finger goes on at its end.
FINGER_LEAVES_S = 0.11
# C_cut, per second a note is cut short: the finger that plays it strikes another key
# while it sounds (from FINGER_LEAVES_S before that onset to the note's end, where that
# is more than HOLD_ALLOWANCE_S), so a free finger takes the next note. Tuned on the shared
# MIDI files and the Beringer book (above it a repeated note changes finger in Pachelbel's
# canon); docs/tuning-log.md.
CUT_SHORT_COST = 40.0
# A held key changes finger (a silent substitution). Motion animates it as the key held
# by the finger that struck it while that finger reaches it, then let go (posing.arrival.
# last_chord: posing no longer holds it with that finger), so it costs what a second of a
# note cut short does (docs/tuning-log.md, branch sinks17).
SUBSTITUTION_COST = CUT_SHORT_COST

# --- Runs of single notes (scales, arpeggios, broken chords; beyond the paper) -----------
RUN_BREAK_RATIO = 1.5  # a run ends where the next onset comes this much later than the last (as BREATH_RATIO)
ANCHOR = 8.0  # per note of a run's anchor key not under the thumb (textbook fingerings; tuned)
WEAK_FINGER = 2.0  # per note of a scale passage played by the ring finger (Parncutt et al. 1997, rule 5; tuned)
SAME_KEY_OTHER_FINGER = 2.0  # per note: a key of a run played by a finger not its usual one (tuned)
# ... where an arpeggio turns, begins or ends on a black key, per note off the finger its
# rule gives: at a corner on the little finger's side (the top of a right-hand one, the
# bottom of a left-hand one) the run's own finger (D7 from G, top: C-sharp 4, not 5;
# B-flat major, left hand: B-flat 2 3, not 4), as Beringer & Dunhill keep it at 51 of 53
# right-hand tops; at a turn on the thumb's side the index (53 of 53 left-hand tops),
# and a note between it and the thumb the middle finger for a third or less to it, the
# ring finger for a fourth (every such left-hand top of the book);
# where a right-hand arpeggio begins on black keys, the index on the first ("those
# beginning on a black note in any position in the right hand begin on the second
# finger, the thumb on the first white key following", The Musician, May 1921,
# "Fingering Seventh Chords"), and the book ends such a line the same way back. Tuned
# on the Beringer book's tuned keys (10 to 24 the same there; docs/tuning-log.md).
BLACK_KEY_CORNER = 12.0
SCALE_GROUP = 8.0  # per note of a scale passage off its finger in the textbook scale (as ANCHOR)
# Per thumb passage within a chord figure (runs.chord_figure_costs): a broken chord is
# fingered as its block chord, one hand shape (teachers; Beringer & Dunhill). Tuned.
CHORD_FIGURE_PASSAGE = 8.0
# ... and in CHORD_SHAPE's five-finger position, fully for three notes (a broken triad,
# C E G: 1 3 5), by this share for a figure of four or five (C E G C: 1 2 3 5, where the
# ring or the middle finger by the little one decides). Tuned on the Beringer book.
OCTAVE_FIGURE_SHAPE = 0.5

# --- Idle fingers (section 3.2) ----------------------------------------------------------
LOOKAHEAD = 4  # at most four idle fingers to pre-place, so at most four chords ahead (the paper)
NUDGE = (-0.5, 0.5, 0.5, -0.5, -0.5)  # per finger 1..5, white keys (the paper, figure 4)
OCCUPIED = 0.5  # a fingertip closer than half a key to another one is in its way (figure 4)

# --- Notes one hand cannot play ----------------------------------------------------------
# A chord beyond reach that the other hand cannot take is rolled upwards, as pianists with
# smaller hands roll a tenth: its upper notes struck this long after the others (estimate:
# a quick roll, within score.constants.ROLL_TOLERANCE; the hand shifts a few centimetres).
ROLL_DELAY = 0.12

# --- Evaluation ---------------------------------------------------------------------------
# Onsets of performed or quantised MIDI a beat division apart differ by rounding: a gap this
# close to LIFT_AND_MOVE_S is that time, not less.
GAP_TOLERANCE_S = 0.005
