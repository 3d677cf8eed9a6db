"""Every tunable number of the motion stage (Zhu et al. 2012, section 6), with its source.

Times in seconds, lengths in metres (frame of ``assets.keyboard``). Where the paper used
its own motion capture (which we do not have), the number is a published figure or a
stated estimate, and the comment says which.
"""

# --- Key stroke phases (section 4: press, hold, release) ------------------------------
# Key travel (touch to key bed) gets much shorter as loudness grows (Goebl, Bresin and
# Galembo, "Touch and temporal behavior of grand piano actions", JASA 118(2), 2005:
# tens of ms for struck mf-ff strokes, far longer for very soft pressed ones). The two
# end points below are our estimates for struck touch, interpolated linearly in velocity.
STRIKE_TIME_SOFT = 0.045  # key travel time at velocity 1
STRIKE_TIME_LOUD = 0.025  # at velocity 127
# The finger's force on a struck key grows from the touch, so the key accelerates all the
# way to the key bed: its angle goes as (t / travel time) ** STRIKE_EASE_POWER (our
# estimate: a force growing linearly from zero gives t ** 3), keyed at STRIKE_EASE_AT of
# the travel time (the key passes half its travel 21% of the travel time before the onset).
STRIKE_EASE_POWER = 3.0
STRIKE_EASE_AT = (0.5, 0.8)
RELEASE_TIME = 0.060  # key rising back after release, under its own weight (estimate)
# A re-struck key must be seen up: at least this long at rest between two strikes (and
# at least one frame, see timing.key_timing) where the notes leave the time for it.
MIN_UP_TIME = 0.030
MIN_HOLD_TIME = 0.010  # the shortest time a key stays on the key bed
# A key its finger must let go of at once (its next key is struck too soon for the key
# to rise at its own speed first) rises faster, with the finger, but in no less than this
# (estimate: a frame at 60 fps; timing.release_by).
MIN_RISE_TIME = 0.016
# A key that starts rising more than this before its note's end is not held (a release
# may begin this early, issue 17's measure): the note is reported with the reason
# (motion.build, PerformanceMotion.unheld).
UNHELD_ALLOWANCE = 0.050
# A grand's double escapement re-strikes a key that has risen only part of the way: the
# repetition lever resets the jack under the hammer as the key is partly released ("The
# Piano Deconstructed", piano.christophersmit.com, repetition lever and spring), at half
# way back, which lets a grand repeat a note about 14 times a second, 71 ms a stroke
# (craftpiano.com's action timeline, 2026); how fast is set by the key's return speed and
# how far it must return (Ed Foote, RPT, Piano Technicians Guild list, January 2006). A key
# struck again sooner than a full rise, a rest at the top and a strike allow once its note
# is held (to UNHELD_ALLOWANCE before its end) rises this share of its travel (our
# estimate: a little past the half way the action needs) and is struck from there, at its
# own speeds (51-63 ms for both; with MIN_HOLD_TIME the action's 14 a second), the rest at
# the top cut to the time left (the lever needs none: none where the notes abut), rise and
# strike faster where even that does not fit, down to MIN_RISE_TIME and MIN_STRIKE_TIME.
REPEAT_RISE = 0.6
# Notes of one key closer still (struck again before their end): the hold may be shorter
# than MIN_HOLD_TIME, down to the rest of the onset-to-onset interval after this share of
# it, which the rise, the rest and the strike share.
REPEAT_SQUEEZE = 0.75
# Two notes of one key closer than this are one keystroke (the importer's duplicates).
SAME_STROKE_INTERVAL = 0.005

# --- Finger approach / lift (the finger above its key before and after a stroke) -------
# The fingertip starts a struck (non-legato) stroke from above the key; 1 cm is our
# estimate (Zhu et al. give no figure; struck touch from a height is described by Goebl
# et al. 2005, above).
APPROACH_LIFT = 0.010
APPROACH_TIME = 0.060  # descent from the lift height to the key top
LIFTOFF_TIME = 0.060  # rise from the key top after release
HOVER_CLEARANCE = 0.002  # moving / waiting fingertips stay at least this far above any key top
# ... of every key within PAD_MARGIN across and along: the pad point (tail of the .03
# bone) has a fingertip around it (pads ~15 mm wide), and IK places it within a few mm
PAD_MARGIN = 0.006
# A releasing fingertip rides its key all the way up; where its hand moves on meanwhile,
# the key is up while still in the finger's reach, judged at this many instants of its
# rise (fingertips.ride_limits).
RIDE_SAMPLES = 13
# A finger meets its key where the key starts down; where the wrist is still arriving
# then, the key starts down once its place is within STRIKE_REACH_TOL of the finger's
# workspace (posing's model), judged at STRIKE_SAMPLES instants of the strike, and goes
# down faster, in no less than MIN_STRIKE_TIME (fingertips.strike_limits, timing.strike_by).
STRIKE_SAMPLES = 9
STRIKE_REACH_TOL = 0.003
MIN_STRIKE_TIME = 0.016
MIN_FREE_TIME = 0.02  # a finger lifts off and re-approaches separately only with this much time between
MIN_MOVE_TIME = 0.02  # a waiting fingertip arrives at least this long after lifting off

# --- Wrist arc between chords (section 6.1, eq. 17) -------------------------------------
# Mid-transition lift = V(i) * D(i, i-1) * H(|dP|). V linear in velocity, D linear in the
# time available, H the basic height, inversely proportional to the wrist translation as
# the paper states. Basic height 2.5 cm: our estimate (figure 10 shows the rise, the text
# gives no number).
LIFT_BASE_HEIGHT = 0.025
LIFT_TRANSLATION_SCALE = 0.10  # H = LIFT_BASE_HEIGHT / (1 + |dP| / LIFT_TRANSLATION_SCALE)
LIFT_VELOCITY_FLOOR = 0.4  # V at velocity 0; V = 1 at velocity 127
LIFT_FULL_DURATION = 0.8  # D reaches 1 when the transition lasts this long (linear below)
# The hand leaves a chord early enough to move to the next at this average speed (m/s,
# estimate) and to have MIN_TRANSITION_TIME before the fingers' approach.
LEAP_SPEED = 1.0
# ... but where that would take the hand off keys still down (a detached chord: its keys
# up before the next onset; or keys, legato too, that their fingers could not reach from
# where the wrist arrives, legato.keys_to_wait_for), it waits for them to rise and moves
# late and fast (keys down past that, until it: the way then with the turn's swing,
# wrist_arc.pose_distance): in
# FAST_TRANSITION_TIME plus the way at FAST_LEAP_SPEED (m/s, mean over the minimum-jerk
# move, peak 1.875 times that). Estimates: a pianist's jump is a horizontal move "greatly
# accelerated" to leave time to find the keys (C. C. Chang, "Fundamentals of Piano
# Practice", on jumps); tuned on our studies (docs/tuning-log.md).
FAST_TRANSITION_TIME = 0.06
FAST_LEAP_SPEED = 2.0
# ... and a wait past the keys' end leaves the leap's turn time enough to peak at no more
# than this (rad/s: a hand's fast turn, the evaluator's FAST_TURN_SPEED of 300 deg/s).
LEAP_TURN_SPEED = 5.24  # (300 deg/s)
# A held finger follows its hand's move on by about this far (estimate: about two white
# keys): a key let go early on a longer move that the hand could not make after the
# note's end is reported as the hand leaving (build._leaps), not as out of reach.
HOLD_REACH = 0.05
# ... and wherever the wrist, on its way, takes a held fingertip's place on its key more
# than this out of the finger's workspace (posing's model, which keeps ANGLE_MARGIN
# inside the rig's limits), the key is up before (build._reach_releases): IK would drag
# the pad along the key, across it into a neighbour or up off it, whichever way the
# joint limits let the chain go. Tuned on the shared files (docs/tuning-log.md).
HELD_REACH_TOL = 0.008
# ... and until then the held pad's target slides along its key's top to where the
# finger reaches it from the wrist as it is (fingertips._held_in_reach: the pad stays on
# the key rather than IK leaving it above or in it), HELD_EDGE inside the key's outline,
# found in HELD_PROJECTIONS alternating projections (onto the workspace, onto the top).
HELD_EDGE = 0.002
HELD_PROJECTIONS = 20
# A slide is made whole where it leaves the target within the first of these (m) of the
# workspace (the rig's IK reaches about 1 mm beyond posing's model), not at all from the
# second on (the hand is leaving: the pad is dragged off the key anyway, and a slide
# would only take it further), in between in part. Estimates.
HELD_SLIDE_GAP = (0.001, 0.003)
# A key held into the next chord's onset (its note ends within LEGATO_OVERLAP of it) that
# the next pose cannot reach: the wrist arrives only part of the way there, the farthest
# of LEGATO_SHARES from which the held key stays in reach and the next chord's keys are
# within NEW_REACH_TOL of theirs (legato.legato_arrivals); it covers the rest after the
# onset, in the next chord's hold (up to CATCH_UP_MAX), as the paper's crossover moves on
# after the thumb is down (4.2).
LEGATO_OVERLAP = 0.05
LEGATO_SHARES = tuple(i / 20 for i in range(21))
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
NEW_REACH_TOL = 0.001
CATCH_UP_MAX = 0.25
# How far the pads are from the wrist, for how far a turn of the hand swings them
# (m per radian; the medium hand's middle finger is about 0.1 m long from the wrist).
HAND_REACH = 0.1
MIN_TRANSITION_TIME = 0.10
TRANSITION_FRAMES_PER_KEY = 1.0  # one transition sample per frame (reaching profile)
TRANSITION_KEYS = (2, 16)  # at least / at most this many segments per transition

# --- Wrist compensation after a strike (section 6.3) -------------------------------------
# Reaction of the wrist to the key's force: up-down after soft notes, down-up-down after
# loud ones; amplitude proportional to velocity. Zhu et al. took the size from their motion
# capture, which we do not have: 4 mm at velocity 127 is our estimate.
COMPENSATION_AMPLITUDE = 0.004
COMPENSATION_TIME = 0.25  # duration of the response after the onset
COMPENSATION_MIN_TIME = 0.08  # skip the response when the hand moves on sooner
LOUD_VELOCITY = 80  # at and above: down-up-down (about "f" in the usual MIDI dynamics mapping)
# The response is cut to the largest of these shares that keeps every key down after the
# onset in its finger's reach (legato.compensation_room): a raised wrist lifts an
# extended finger off a held key (docs/tuning-log.md).
COMPENSATION_SHARES = (0.0, 0.5, 1.0)

# --- Non-instructed fingers (section 6.2, eqs. 18-19) ------------------------------------
# S[i][j]: relative motion (normalised regression slope) of finger i while finger j makes
# an instructed flexion-extension movement; right hand, self-paced: the quantity Zhu et
# al. take from Hager-Ross and Schieber, "Quantifying the independence of human finger
# movements", J. Neurosci. 20(22):8542-8550, 2000. Their tables were not available to us:
# the numbers below are OUR RECONSTRUCTION of the published pattern (coupling strongest
# between neighbours, weakest for the thumb, ring the least independent), rounded to
# 0.05, not the paper's values. Their (1 - stationarity index) ratios index : middle :
# ring : little come to 1 : 1.9 : 2.8 : 1.8, close to the 1 : 1.8 : 2.8 : 1.7 quoted
# (second-hand) from the paper's table 2. Replace with the published table when at hand.
FINGER_SLOPES = (
    # instructed:  1     2     3     4     5
    (1.00, 0.05, 0.04, 0.04, 0.04),  # thumb
    (0.08, 1.00, 0.22, 0.10, 0.06),  # index
    (0.05, 0.20, 1.00, 0.45, 0.18),  # middle
    (0.05, 0.15, 0.55, 1.00, 0.55),  # ring
    (0.04, 0.08, 0.20, 0.50, 1.00),  # little
)
# Y_max(i) of eq. 19: the largest sympathetic drop of a finger; one instructed stroke
# (approach lift + key dip), since S is a ratio of finger i's motion to finger j's.
SYMPATHY_RETURN_TIME = 0.10  # back at the waiting height this long after the onset

# --- IK / FK (section 4: IK for strike, hold, release; FK in between) -------------------
IK_FREE_INFLUENCE = 0.6  # IK weight mid-way through a long free movement
IK_BLEND_MIN_TIME = 0.40  # free movements shorter than this stay on IK
# The FK pose blended in where IK influence < 1 is the one that reaches the target
# (motion.finger_reach.fk_angles), so the blend moves the pad along its path.

# --- Spacing between fingertips of one hand ----------------------------------------------
# Fingertip pads are about 15 mm wide; waiting fingertips keep at least this x distance
# from their neighbours so the pads do not overlap much (estimate).
MIN_FINGERTIP_GAP = 0.012
CROSS_CLEARANCE = 0.015  # a moving fingertip passing a neighbour goes this far above it (a finger's thickness)
CROSS_LIFT_SPEED = 0.5  # m/s: how fast that extra lift comes and goes (estimate)
# The wrist's path keeps the palm posing's PALM_CLEARANCE above the key tops, looked at
# every PALM_STEP (as PAD_GAP_STEP; between, within REACH_MARGIN of it), the raise coming
# and going at PALM_RISE_SPEED (estimate, half CROSS_LIFT_SPEED: the whole hand), keyed
# PALM_KEYS times a frame (the evaluation's sub-frames).
PALM_STEP = 0.002
PALM_RISE_SPEED = 0.25
PALM_KEYS = 4

# Where a key kept as it is beside a stroke (an approach, a lift-off) is out of the
# finger's relaxed reach, the free targets next to it come from its place over
# LIFTOFF_TIME / APPROACH_TIME (fingertips._stretch_eased) rather than being pulled in at
# once: not at all where it is out by the first of these (m: a smaller pull is no jump,
# and a target kept out of reach longer lets IK stretch the pad into the keys), wholly
# from the second (the evaluator's jumps are 20 mm), in between in part. Estimates.
STRETCH_EASED = (0.005, 0.015)
# Free (moving or waiting) fingertips keep at least this x distance from their
# neighbours at every moment (fingertips._spaced_free_moves; estimate); a free thumb from
# the index too, but not where the hand crosses over or under, and held off by no more
# than THUMB_HOLD_OFF_MAX (further past it, the index is on its way past, in a leap;
# estimate, two gaps).
MIN_MOVING_GAP = 0.012
THUMB_HOLD_OFF_MAX = 0.024
# Free fingertips of one hand keep at least this far from the other hand's (pad centres;
# pads are about 15 mm wide, so closer would put one through the other; hands_apart).
HANDS_GAP = 0.016
# Fingertips of a hand keep at least this far apart (pad centres, 3D, where the fingers
# reach their targets from the wrist) after the pull into reach (fingertips._pads_apart):
# issue 17's 5 mm between pads with room for IK; the push comes and goes at PAD_GAP_SPEED
# (as CROSS_LIFT_SPEED), looked at every PAD_GAP_STEP where two come near.
PAD_GAP = 0.008
PAD_GAP_SPEED = 0.5
PAD_GAP_STEP = 0.002
HANDS_SHIFT_SPEED = 0.5  # m/s: how fast such a shift comes and goes (estimate, as CROSS_LIFT_SPEED)
# A free (waiting or moving) fingertip target stays this far inside the finger's reach
# (tip-base distance of the extended finger) from the wrist as it is at that moment, so
# IK reaches it rather than stretching the chain towards it (and the pad into the keys).
REACH_SLACK = 0.004
# A free thumb (waiting or on its way, not beside a stroke) keeps its MCP and IP flexed
# at least this much (degrees; the IP follows the MCP, posing.constants.THUMB_IP_PER_MCP):
# its target is drawn towards its base until the coupled chain is that curled, as a
# relaxed thumb hangs by the index rather than lying straight along the keys (the
# resting hand's slightly flexed thumb, Kapandji, "The Physiology of the Joints", vol. 1;
# estimate).
THUMB_RELAXED_FLEX = 30.0

# --- Pedals ------------------------------------------------------------------------------
PEDAL_PRESS_TIME = 0.05  # time for the foot to bring a pedal down / let it up (estimate)

# --- Keys of the curves ------------------------------------------------------------------
MIN_KEY_STEP = 1e-4  # keys closer in time than this are merged (float32 frames stay ordered)
# Blender's FCurve.update merges keys less than 0.01 frame apart (the first's frame with
# the last's value: a pad then leaves its key as the key reaches its top); a fingertip's
# free keys closer than this to a neighbour are dropped (fingertips._apart_in_frames).
KEY_FRAME_GAP = 0.011
SETTLE_TIME = 0.5  # after the last release, before the performance ends

# A hand with IDLE_TIME (s) between its keys' release and its next chord's onset moves
# aside meanwhile (wrist_arc.wrist_path), IDLE_SETTLE after the release, in
# IDLE_MOVE: up and away from the other hand by IDLE_AWAY (right hand; the left one's x
# mirrored), its free fingertips with it, so the other hand can play where it was (a
# beginner's piece passes middle C from one hand to the other). Estimates.
IDLE_TIME = 1.5
IDLE_SETTLE = 0.2
IDLE_MOVE = 0.5
IDLE_AWAY = (0.08, -0.03, 0.05)
