"""Numbers of the posing stage (paper sections 4 and 5), each with where it comes from.

Lengths in metres, angles in degrees unless the name says otherwise. Everything here is
for the right hand; the left hand is its mirror image (see ``posing.kinematics``).
"""

from ..assets import keyboard
from ..fingering.constants import LIFT_AND_MOVE_S

# --- 4.1.1 contact points on the keys ------------------------------------------------
# Where the thumb's pad touches a white key along it (y from the front edge; the other
# fingers further in, see fingertips.white_contact_y): pianists strike white keys a
# finger-pad or two behind the front edge (Sandor, "On Piano Playing", 1981, ch. 3;
# Zhu et al. fig. 14 shows the same), and move in towards the black keys, just in front of
# them, when the hand also plays black keys (so the fingers need not reach in and out).
WHITE_CONTACT_Y = 0.020
WHITE_CONTACT_Y_NEAR_BLACK = keyboard.BLACK_KEY_FRONT_Y - 0.008
# "Nearby" black key: within this many white-key widths of the white key.
NEAR_BLACK_KEYS = 3.0
# Black keys are struck on their front part: 1.5 cm behind the front of the key top.
BLACK_CONTACT_Y = keyboard.BLACK_KEY_FRONT_Y + keyboard.BLACK_KEY_FRONT_SLOPE + 0.015
# A chord of black and white keys that the hand cannot span so (an octave on black keys
# with white keys inside: A-flat C E-flat A-flat) is played with those white keys further
# in, on their narrow part between the black keys, level with the black keys' contact, as
# pianists do with the whole hand moved in (Sandor 1981, ch. 3, the hand's "in and out").
WHITE_CONTACT_Y_BETWEEN_BLACK = BLACK_CONTACT_Y
# A finger that is not on a key waits this far above the key top under it (the paper's
# non-instructed fingers rest just above their pre-placed keys, section 3.2).
HOVER_Z = 0.010

# --- finger kinematics (the rig's own joints, ``assets.hand_geometry``) ---------------
# The IK model couples the last joint to the middle one, as the tendons do: DIP flexion
# is about 2/3 of PIP flexion (Rijpkema and Girard, "Computer animation of
# knowledge-based human grasping", SIGGRAPH 1991; Lee and Kroemer 1993). For the thumb
# IP = MCP (same authors' thumb rule of thumb, kept inside both joints' limits) and no
# CMC axial rotation. Poses with the coupling are a subset of the rig's joint space, so a
# target this model reaches the rig's IK reaches too.
DIP_PER_PIP = 2.0 / 3.0
THUMB_IP_PER_MCP = 1.0
# Middle-joint ranges the coupled model uses: PIP 0..100 (so DIP 0..67, inside -10..80);
# thumb MCP 0..55 (so IP 0..55, inside -15..80).
FINGER_FLEX_RANGE = (0.0, 100.0)
THUMB_FLEX_RANGE = (0.0, 55.0)
# Constraints are met with this much room inside every limit, so the rig's IK (and the
# checks with assets.hand_geometry.within_limits) never end up on a limit.
ANGLE_MARGIN = 1.0  # degrees
REACH_MARGIN = 0.001  # m
# The palm's lowest corners (assets.hand_geometry.palm_corners) stay this far above the
# key tops under them: issue 17's 5 mm, and REACH_MARGIN's 1 mm of room. Under them: a
# white key's top from PALM_FRONT in front of the keys' front edge (the front edge's
# step counts) and a black key's from their front on (across the whole keyboard: the
# palm's corners are not tested against each black key, the black ones stand closest).
PALM_CLEARANCE = 0.006  # m
PALM_FRONT = 0.005  # m

# --- 4.1.2 wrist position ------------------------------------------------------------
# Per-finger weights of the wrist position. Across the keys: thumb and little finger
# dominate (paper 4.1.2). Along the keys and up: priority 1, 5, 2, 4, 3 (paper 4.1.2).
WRIST_WEIGHTS_ACROSS = (4.0, 1.0, 0.5, 1.0, 4.0)
WRIST_WEIGHTS_ALONG = (5.0, 4.0, 2.0, 3.0, 1.0)
# Non-instructed fingers only hover, so they pull the wrist this much less.
NON_INSTRUCTED_WEIGHT = 0.2

# --- 4.1.3 wrist orientation ---------------------------------------------------------
# Eq. 6: the hand's pitch rises (the wrist drops towards the keys) as the fingers spread,
# from the standard pose (five neighbouring white keys, d = 4, pitch 0 = the rig's rest
# orientation) to the widest spread, by at most PITCH_SPREAD (the paper's Theta; it gives
# no number: 10 deg drops the wrist of the reference hand ~2 cm, as pianists do for
# octaves, Sandor 1981 ch. 9).
PITCH_STANDARD = 0.0
PITCH_SPREAD = 10.0
STANDARD_SPREAD_KEYS = 4.0  # d(thumb, little) of the standard pose, white keys
# The standard chords eq. 5 is solved on (right hand, fingers 1..5, MIDI pitches): the
# standard poses d = 4 and d = 7 of eq. 7, and lopsided ones so the wrist turns.
STANDARD_CHORDS = (
    (60, 62, 64, 65, 67),  # C D E F G, d = 4
    (60, 64, 67, 69, 72),  # C E G A C, d = 7
    (57, 62, 64, 65, 67),  # thumb stretched down to A
    (60, 62, 64, 65, 71),  # little finger stretched up to B
    (60, 64, 65, 67, 69),  # index stretched
    (60, 62, 64, 67, 69),  # ring stretched
    (59, 61, 63, 64, 66),  # B major five-finger position: black keys, hand further in
    (60, 62, 65, 67, 69),  # middle finger stretched
)
# How much each joint counts in the "least effort" fit of the standard poses (the
# synthetic motion capture that eq. 5 is solved on): deviation at the MCP is dearer
# than flexion, as in the Parncutt et al. 1997 model where stretching costs most.
EFFORT_WEIGHTS = (3.0, 1.0, 1.0)  # (deviation, base flexion, middle flexion)
# Turning the wrist away from the forearm's line costs too (ulnar/radial deviation of
# the wrist has a range of only about -20..+30 deg, Hume et al. 1990).
EFFORT_WRIST_YAW = 3.0

# A chord that eq. 5-7's orientation leaves out of reach (a wide stretch: an octave or
# more for 1-5, a sixth for 1-2) gets the smallest extra turn and tilt that reaches it
# (``optimise._stretch_turn``), within these bounds (degrees). Yaw: the wrist's own
# radial/ulnar deviation spans about -20..+30 deg (Hume et al. 1990) and the forearm
# turns about the elbow as well; roll: the forearm's pronation/supination, about
# +-80 deg (AAOS 1965), of which a tilt onto the little-finger side uses a small part.
STRETCH_YAW = 30.0
STRETCH_ROLL = 20.0
# A stretch the hand reaches only flat, its palm in the keys, is looked for again with the
# hand pitched up by up to this much as well (degrees; ``optimise._higher_wrist``): the
# wrist higher and the fingers more curled, as pianists take a wide chord from a high
# wrist (Sandor 1981, ch. 9; the hand's own wrist extension spans about 70 deg, AAOS 1965).
STRETCH_PITCH = 30.0
# Other wrist places (m) a stretch turn is looked for from where the first two fail: the
# solve is not convex, and from one place its end can flip with the last bits of the start.
STRETCH_RESTARTS = ((0.003, 0.0, 0.0), (-0.003, 0.0, 0.0), (0.0, 0.003, 0.0), (0.0, -0.003, 0.0))

# --- 4.2 crossovers ------------------------------------------------------------------
# The wrist moves this fraction of the way from the anchor finger's key towards the key
# the crossing finger goes to, before the crossing (the paper measured it on motion
# capture, per finger crossed; we have none, so about a third, more for farther fingers).
CROSS_SHIFT = {2: 0.30, 3: 0.35, 4: 0.40}
# The farthest a crossing finger passes under or over (five white keys; arpeggios cross
# to a fourth, three): a leap flagged as a crossing (the top of a run, then back down to
# the start of the next) is a shift of the hand, not a crossover.
CROSS_REACH = 5 * keyboard.WHITE_KEY_WIDTH
# Nor is it where the anchor finger lets its key go this long (s) before the next chord:
# the hand has time to lift and move, and posed as a crossover it turns needlessly far
# (docs/tuning-log.md).
CROSS_RELEASED = LIFT_AND_MOVE_S
# The anchor finger's turn (eq. 10) is looked for within this many degrees either way
# (estimate: the wrist's radial/ulnar deviation, as STRETCH_YAW).
CROSS_TURN = 30.0

# --- 4.3 rolled chords ---------------------------------------------------------------
# The wrist shifts at most this far either way to balance eq. 11 (estimate: a third of a
# hand's width).
ROLL_SHIFT = 0.02

# --- 5 optimisation ------------------------------------------------------------------
# Eq. 12 weight between cm of translation and degrees of rotation (the paper's default 1).
ROTATION_WEIGHT = 1.0
# Eq. 15 bounds around the initial wrist position (zeta_1 = zeta_2; the paper gives no
# numbers): a few cm across and along, less up and down.
ZETA = (0.03, 0.03, 0.015)
# Smoothing of the norms of eq. 12: sqrt(d^2 + eps^2), in cm and degrees.
SMOOTH_EPS = 0.1
# A chord whose smallest margin (radians) stays below -NEAR_FEASIBLE after the
# vectorised repair is out of reach; above it, it gets an exact per-chord solve.
NEAR_FEASIBLE = 0.02
# Window of chords optimised together and the overlap with the next window.
WINDOW = 16
OVERLAP = 3

# --- legato arrivals (``arrival``: where the wrist is at an onset a key is held into) ---
# Which keys are down at an onset, as the motion stage's key strokes time them
# (motion.timing): a key rises in RELEASE_TIME, starting half of it before its note's end
# (half way up, the damper back on the string, as the note ends), and stays down at
# least MIN_HOLD_TIME.
RELEASE_TIME = 0.060  # key rising back after release, under its own weight (estimate)
MIN_HOLD_TIME = 0.010  # the shortest time a key stays on the key bed
# A held key more than this out of its finger's workspace (this model's, which keeps
# ANGLE_MARGIN inside the rig's limits) is not held: IK would drag the pad along the key,
# across it into a neighbour or up off it, whichever way the joint limits let the chain
# go. The motion stage lets such a key up before the wrist takes it that far
# (motion.build._reach_releases). Tuned on the shared files (docs/tuning-log.md).
HELD_REACH_TOL = 0.008
# A key held into the next chord's onset (its key still down LEGATO_OVERLAP before it)
# that the next pose cannot reach: the wrist arrives only part of the way there, the
# farthest of LEGATO_SHARES from which the held key stays in reach and the next chord's
# keys are within NEW_REACH_TOL of theirs; the motion stage covers the rest after the
# onset, as the paper's crossover moves on after the thumb is down (4.2).
LEGATO_OVERLAP = 0.05
LEGATO_SHARES = tuple(i / 20 for i in range(21))
NEW_REACH_TOL = 0.001
# ... and where no place on that way will do, the same way with the hand shifted across
# the keys away from the other hand (m; towards it the two thumbs meet), raised or
# lowered (m), turned about the vertical and rolled onto the little finger's or the
# thumb's side (degrees), every combination (estimates: the paper's crossover turns the
# hand to keep the crossed finger on its key, 4.2, eq. 10, and posing rolls it for a
# stretch; wider turns swing the hands too fast, docs/tuning-log.md).
LEGATO_TURNS = {
    "shift": (0.0, 0.015),
    "raise": (-0.01, 0.0, 0.01),
    "yaw": (-10.0, 0.0, 10.0),
    "roll": (-10.0, 0.0, 10.0),
}
# Looked for only where the way misses the keys by less than this (m): a turn keeps no key
# the way misses by more (docs/tuning-log.md).
LEGATO_TURN_REACH = 0.02
# ... and where the grid misses too, a place near the next pose within these bounds
# (shift outwards, along the keys, raise (m); pitch, roll, yaw (degrees)), found
# continuously in LEGATO_REFINE_STEPS steps: the grid's magnitudes, and along the keys,
# which the grid leaves out. No pitch: a pitched hand aims at its tolerances' edge and
# brings a thumb it keeps down too near the other hand's (docs/tuning-log.md).
LEGATO_REFINE = ((0.0, 0.02), (-0.015, 0.015), (-0.015, 0.015), (0.0, 0.0), (-10.0, 10.0), (-10.0, 10.0))
# ... and where no such place will do, one near the pose the hand leaves, within these
# bounds (either way across the keys: the hand stays while the new finger reaches, then
# follows). Bounds and steps tuned on the shared files (docs/tuning-log.md).
LEGATO_REFINE_LEAVING = ((-0.03, 0.03), (-0.02, 0.02), (-0.015, 0.015), (0.0, 0.0), (-10.0, 10.0), (-10.0, 10.0))
LEGATO_REFINE_STEPS = 20
# How far the pads are from the wrist, for how far a turn of the hand swings them
# (m per radian; the medium hand's middle finger is about 0.1 m long from the wrist):
# a wrist's distance from a pose (arrival.pose_distance) and the search's units.
HAND_REACH = 0.1
