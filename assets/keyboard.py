"""Geometry of a standard 88-key piano keyboard (A0 = MIDI 21 to C8 = MIDI 108).

Frame (metres, Blender's axes): x runs across the keyboard from bass to treble with
x = 0 at the middle of the keyboard; y runs along the keys away from the player, with
y = 0 at the front edge of the white keys; z is up, with z = 0 at the top of a white key
at rest. The paper's axes map as: paper Z (across) = our x, paper X (along the key) =
our y, paper Y (up) = our z.

Sources: key widths, lengths, black-key height and dip are the usual figures for
modern acoustic pianos (Steinway/Yamaha service data; Wikipedia "Musical keyboard",
section "Size and historical variation"): octave 164-165 mm over 7 white keys, white key
about 23.5 mm wide and 150 mm long on top, black key about 13.7 mm wide at the top,
95 mm long, 12.7 mm above the white keys, key dip about 10 mm at the front edge.
Black-key placement: the tops of C, C#, D, D#, E divide the width of three white keys
into five equal parts and F .. B divide four white keys into seven, which is how real
keyboards place them (C# and F# lean left, D# and A# lean right, G# is centred).
"""

import numpy as np

LOWEST_PITCH = 21  # A0
HIGHEST_PITCH = 108  # C8
MIDDLE_C = 60  # C4
OCTAVE = 12  # semitones
NUM_KEYS = HIGHEST_PITCH - LOWEST_PITCH + 1

WHITE_KEY_WIDTH = 0.0235
WHITE_KEY_GAP = 0.0010  # visible gap between neighbouring white keys
WHITE_KEY_LENGTH = 0.150
WHITE_KEY_THICKNESS = 0.022
BLACK_KEY_WIDTH = 0.0137
BLACK_KEY_LENGTH = 0.095
BLACK_KEY_HEIGHT = 0.0127  # top of a black key above the top of a white key
KEY_DIP = 0.010  # travel of a white key's front edge when fully down
# Keys pivot on the balance rail, well behind the visible key (about 250 mm behind the
# front edge on a grand action); the dip at the front edge sets the rotation angle.
KEY_PIVOT_Y = 0.250
KEY_PRESS_ANGLE = float(np.arctan2(KEY_DIP, KEY_PIVOT_Y))  # radians, same for every key

BLACK_PITCH_CLASSES = frozenset({1, 3, 6, 8, 10})
# Centre of each pitch class's key top from the left edge of its octave's C, in metres.
_C_GROUP = 3 * WHITE_KEY_WIDTH / 5  # C..E: five equal parts over three white keys
_F_GROUP = 4 * WHITE_KEY_WIDTH / 7  # F..B: seven equal parts over four white keys
_BLACK_CENTRE_IN_OCTAVE = {
    1: 1.5 * _C_GROUP,
    3: 3.5 * _C_GROUP,
    6: 3 * WHITE_KEY_WIDTH + 1.5 * _F_GROUP,
    8: 3 * WHITE_KEY_WIDTH + 3.5 * _F_GROUP,
    10: 3 * WHITE_KEY_WIDTH + 5.5 * _F_GROUP,
}
_WHITE_INDEX_IN_OCTAVE = {0: 0, 2: 1, 4: 2, 5: 3, 7: 4, 9: 5, 11: 6}
_NUM_WHITE_KEYS = 52
KEYBOARD_WIDTH = _NUM_WHITE_KEYS * WHITE_KEY_WIDTH


def is_black(pitch):
    """True for the black keys (vectorised over numpy arrays)."""
    return np.isin(np.asarray(pitch) % 12, list(BLACK_PITCH_CLASSES))


def _c_left_edge(pitch):
    # White keys from A0 to the C at or below `pitch`: A0 and B0 come before C1.
    octave = pitch // 12 - 1  # MIDI 24 = C1
    return (2 + 7 * (octave - 1)) * WHITE_KEY_WIDTH - KEYBOARD_WIDTH / 2


def _centre_x_scalar(pitch):
    pc = pitch % 12
    if pc in _WHITE_INDEX_IN_OCTAVE:
        offset = (_WHITE_INDEX_IN_OCTAVE[pc] + 0.5) * WHITE_KEY_WIDTH
    else:
        offset = _BLACK_CENTRE_IN_OCTAVE[pc]
    return _c_left_edge(pitch) + offset


_CENTRE_X = np.array([_centre_x_scalar(p) for p in range(128)])


def key_centre_x(pitch):
    """x of the centre of a key's top, for a MIDI pitch or an array of them."""
    return _CENTRE_X[np.asarray(pitch)]


def white_key_distance(pitch_a, pitch_b):
    """Signed distance from key a to key b, in white-key widths (the paper's d(a, b))."""
    return (key_centre_x(pitch_b) - key_centre_x(pitch_a)) / WHITE_KEY_WIDTH


def in_range(pitch):
    return LOWEST_PITCH <= pitch <= HIGHEST_PITCH


NOTE_NAMES = ("C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B")


def pitch_name(pitch):
    """Scientific pitch name, e.g. 60 -> 'C4'."""
    return f"{NOTE_NAMES[pitch % 12]}{pitch // 12 - 1}"


# --- Added for the Blender piano (issue 4): key shapes, case and pedals ---------------
# Key shapes. The white keys' back parts are cut away around the black keys (the
# "notches"); a black key is slightly wider at its base than on top and its front face
# slopes back. Figures from measuring a Yamaha/Steinway keyboard as commonly quoted
# (black key top 13.7 mm, base ~15 mm; white key front part ~50 mm long).
BLACK_KEY_BASE_WIDTH = 0.0150  # width where the black key meets the white key tops
BLACK_KEY_DEPTH = 0.010  # how far a black key reaches down below the white key tops
BLACK_KEY_FRONT_SLOPE = 0.006  # top front edge set back from the base front edge
BLACK_KEY_FRONT_Y = WHITE_KEY_LENGTH - BLACK_KEY_LENGTH  # 55 mm behind the front edge
KEY_NOTCH_CLEARANCE = 0.0008  # gap between a black key and the white keys around it
# The hinge of every key (its Blender origin) is the balance-rail point, at the key's
# underside: (key centre x, KEY_PIVOT_Y, KEY_PIVOT_Z). Pressing a key is rotating it by
# +KEY_PRESS_ANGLE about +x (rotation_euler.x), which lowers a white key's front edge by
# KEY_DIP; a black key's front, nearer the pivot, goes down by about 7.8 mm.
KEY_PIVOT_Z = -WHITE_KEY_THICKNESS


def key_top_z(pitch, y, angle=0.0):
    """z of a key's top surface at distance ``y`` along it (vectorised), the key turned
    by ``angle`` (0 at rest .. KEY_PRESS_ANGLE fully down) about its pivot: white tops
    are at 0 and black ones BLACK_KEY_HEIGHT higher at rest, and the top plane turns
    about the pivot line."""
    h = np.where(is_black(pitch), BLACK_KEY_HEIGHT, 0.0) - KEY_PIVOT_Z
    return KEY_PIVOT_Z + (np.asarray(y) - KEY_PIVOT_Y) * np.tan(angle) + h / np.cos(angle)


# Case: an upright piano of the size of a Yamaha U1 (Yamaha's specifications: height
# 121 cm, width 153 cm, depth 61 cm), metres, keyboard frame. Key tops ~73 cm above the
# floor; the arms beside the keys (cheek blocks) take up the width beyond the keyboard;
# key slip in front of the keys; fallboard (open, standing behind the keys), music desk
# leaning on the upper panel, lid on top; the lower panel recessed for the knees.
FLOOR_Z = -0.73
CASE_HALF_WIDTH = 1.53 / 2
CHEEK_WIDTH = CASE_HALF_WIDTH - KEYBOARD_WIDTH / 2  # an arm: keyboard end to the side panel's outside
SIDE_THICKNESS = 0.03  # the side panels, floor to lid
ARM_TOP_Z = 0.035  # cheek blocks' top above the white key tops
ARM_FRONT_Y = -0.035  # the arms and the sides reach this far in front of the keys
KEY_BED_TOP_Z = -WHITE_KEY_THICKNESS - 0.004
KEY_BED_THICKNESS = 0.045
KEY_SLIP_DEPTH = 0.012  # front rail below the key fronts (y < 0)
KEY_SLIP_TOP_Z = -0.012  # its top, below the white key tops
FALLBOARD_Y = WHITE_KEY_LENGTH + 0.002  # where the keys disappear under the fallboard
FALLBOARD_HEIGHT = 0.10  # the open fallboard (nameboard) standing behind the keys
CABINET_FRONT_Y = 0.20  # the upper panel's front
CABINET_BACK_Y = ARM_FRONT_Y + 0.59  # 61 cm deep over all (toe blocks and lid 1 cm beyond)
CABINET_TOP_Z = 1.21 + FLOOR_Z  # the lid's top, 121 cm above the floor
MUSIC_DESK = (0.14, 0.40, 0.40)  # bottom and top above the key tops, half its width
LOWER_PANEL_FRONT_Y = 0.12

# Pedals, left to right: una corda (soft), sostenuto, damper (sustain). Centre-to-centre
# spacing about 6.5 cm; the pedal feet stick out ~12 cm from the lower panel and travel
# about 12 mm at the toe (damper pedal on grands and uprights: 10-15 mm).
PEDAL_NAMES = ("soft", "sostenuto", "sustain")
PEDAL_X = (-0.065, 0.0, 0.065)
PEDAL_PIVOT_Y = LOWER_PANEL_FRONT_Y + 0.03
PEDAL_PIVOT_Z = FLOOR_Z + 0.07
PEDAL_LENGTH = 0.15  # pivot to toe
PEDAL_WIDTH = 0.028
PEDAL_TRAVEL = 0.012  # toe travel when fully down
PEDAL_PRESS_ANGLE = float(np.arcsin(PEDAL_TRAVEL / PEDAL_LENGTH))  # +x rotation


# Where the key tops begin along y: a white key's back part (narrowed by the notches
# around the black keys) from the notch line, a black key's top face from its sloped front.
WHITE_KEY_NOTCH_Y = BLACK_KEY_FRONT_Y - KEY_NOTCH_CLEARANCE
BLACK_KEY_TOP_FRONT_Y = BLACK_KEY_FRONT_Y + BLACK_KEY_FRONT_SLOPE


def white_key_outline(pitch):
    """Top outline of a key as (x_min, x_max) over its front part and (x_min, x_max)
    over its back part (y from WHITE_KEY_NOTCH_Y to the back), in the keyboard frame.
    For a black key both are the top face's span."""
    c = float(key_centre_x(pitch))
    if is_black(pitch):
        half = BLACK_KEY_WIDTH / 2
        return (c - half, c + half), (c - half, c + half)
    front = (c - WHITE_KEY_WIDTH / 2 + WHITE_KEY_GAP / 2, c + WHITE_KEY_WIDTH / 2 - WHITE_KEY_GAP / 2)
    lo, hi = front
    if pitch - 1 >= LOWEST_PITCH and is_black(pitch - 1):
        lo = max(lo, float(key_centre_x(pitch - 1)) + BLACK_KEY_BASE_WIDTH / 2 + KEY_NOTCH_CLEARANCE)
    if pitch + 1 <= HIGHEST_PITCH and is_black(pitch + 1):
        hi = min(hi, float(key_centre_x(pitch + 1)) - BLACK_KEY_BASE_WIDTH / 2 - KEY_NOTCH_CLEARANCE)
    return front, (lo, hi)


def white_key_back_spans(pitches):
    """(n, 2) x_min, x_max of the back part (between the black keys) of each of ``pitches``
    (white_key_outline's second span), vectorised."""
    return _BACK_SPANS[np.asarray(pitches, int) - LOWEST_PITCH]


def key_top_rects(pitch):
    """Top face of a key at rest as two rectangles (x_min, x_max, y_min, y_max), front
    part and back part, in the keyboard frame: a white key's front part from its front
    edge to WHITE_KEY_NOTCH_Y and its back part (white_key_outline) from there to the
    back; a black key's top face, from BLACK_KEY_TOP_FRONT_Y to the back, twice."""
    front, back = white_key_outline(pitch)
    if is_black(pitch):
        rect = (*front, BLACK_KEY_TOP_FRONT_Y, WHITE_KEY_LENGTH)
        return rect, rect
    return (*front, 0.0, WHITE_KEY_NOTCH_Y), (*back, WHITE_KEY_NOTCH_Y, WHITE_KEY_LENGTH)


_BACK_SPANS = np.array([white_key_outline(p)[1] for p in range(LOWEST_PITCH, HIGHEST_PITCH + 1)])
