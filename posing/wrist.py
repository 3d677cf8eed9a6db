"""Initial wrist pose of a chord: position (paper 4.1.2) and orientation (4.1.3, eq. 5-7).

All of it is computed for the right hand (the left hand is mirrored by the caller). Axes
are ours (``assets.keyboard``): the paper's Theta_y (about the vertical) is our Euler z,
"yaw"; its Theta_z (about the axis across the keys) our Euler x, "pitch"; its Theta_x
(about the axis along the keys) our Euler y, "roll".

Eq. 5, yaw = sum_i w_i * Theta(P_Ti, P_W)_y, needs five weights that the paper fits to
motion capture. We have none, so the rig stands in for the pianist, the same way: each of
the standard chords of ``constants.STANDARD_CHORDS`` is played by the rig's hand in its
least-effort pose (wrist position and yaw such that the pads are on the keys with the
joints, and the wrist's turn, as close to the rig's natural curl as possible,
``_least_effort_pose``); that gives, per chord, the wrist yaw and the five ray angles
Theta(P_Ti, P_W)_y, i.e. one equation of eq. 5. The equations, eight chords and
sum(w) = 1 (turning the whole hand about the wrist must turn eq. 5 with it), are solved
for w_1..w_5 by least squares (``eq5_weights``): exactly five equations, as in the
paper, are too ill-conditioned on synthetic poses (two five-finger positions give nearly
the same rays). For the medium hand w = (0.05, 0.28, 0.26, 0.31, 0.10): as in the paper
the thumb counts least and the middle of the hand most (the paper has w_3 largest; here
w_2..w_4 are within 0.05 of each other).

Eq. 6 lowers the wrist (raises the pitch) with the spread of the hand; eq. 7 sets the
roll so the line through the index and ring knuckles keeps the tilt it has in the
standard poses of d = 4 and d = 7 (the parameter Phi), i.e. the hand stays parallel to
the keys when it pitches.
"""

from functools import lru_cache

import numpy as np
from scipy.optimize import least_squares

from ..assets import hand_geometry as hg
from ..assets import keyboard
from ..assets.hand_size import REFERENCE_SPAN_CM, HandSize
from . import constants as C
from .fingertips import contact_points
from .kinematics import HandModel, hand_model


def ray_yaw(tips, pos):
    """Theta(P_Ti, P_W)_y: yaw of the rays from the wrist ``pos`` (..., 3) to the pads
    ``tips`` (..., 5, 3), 0 along +y (the rest direction), positive towards -x."""
    dx = tips[..., 0] - pos[..., None, 0]
    dy = tips[..., 1] - pos[..., None, 1]
    return np.arctan2(-dx, dy)


def eq5_yaw(tips, pos, weights):
    """Eq. 5 and its gradient with respect to the wrist position: (yaw (...,), (..., 3))."""
    dx = tips[..., 0] - pos[..., None, 0]
    dy = tips[..., 1] - pos[..., None, 1]
    r2 = dx * dx + dy * dy
    yaw = (weights * np.arctan2(-dx, dy)).sum(-1)
    grad = np.zeros(yaw.shape + (3,))
    grad[..., 0], grad[..., 1] = (weights * dy / r2).sum(-1), (weights * -dx / r2).sum(-1)
    return yaw, grad


def eq6_pitch(tips, span_keys):
    """Eq. 6 (radians): the wider thumb to little finger, the higher the pitch (lower
    wrist); w_D grows from 0 at the standard spread to 1 at the hand's span."""
    spread = (tips[..., 4, 0] - tips[..., 0, 0]) / keyboard.WHITE_KEY_WIDTH
    w_d = np.clip((spread - C.STANDARD_SPREAD_KEYS) / (span_keys - C.STANDARD_SPREAD_KEYS), 0.0, 1.0)
    return np.radians(C.PITCH_STANDARD + C.PITCH_SPREAD * w_d)


def _knuckle_tilt(model: HandModel, pitch):
    # Tilt (across the hand, before roll) of the index -> ring knuckle line at this pitch.
    b = model.base[3] - model.base[1]
    return np.arctan2(b[1] * np.sin(pitch) + b[2] * np.cos(pitch), b[0])


def eq7_roll(model: HandModel, pitch, phi):
    """Eq. 7 (radians): the roll that gives the knuckle line the standard tilt ``phi``."""
    return _knuckle_tilt(model, pitch) - phi


def span_keys(model: HandModel):
    """The hand's span (assets.hand_size) in white-key widths."""
    return model.geometry.scale * REFERENCE_SPAN_CM / 100 / keyboard.WHITE_KEY_WIDTH


def wrist_position(model: HandModel, tips, instructed, rotation):
    """Paper 4.1.2: each pad, with the hand in its standard curl, says where the wrist
    should be; the wrist is their weighted mean, per axis (thumb and little finger rule
    across the keys, fingers 1, 5, 2, 4, 3 in that order along the keys and up)."""
    r = hg.euler_matrices(rotation)
    offsets = tips - np.einsum("...ij,fj->...fi", r, model.rest_pads)
    scale = np.where(instructed, 1.0, C.NON_INSTRUCTED_WEIGHT)
    w = scale[..., None] * np.array([C.WRIST_WEIGHTS_ACROSS, C.WRIST_WEIGHTS_ALONG, C.WRIST_WEIGHTS_ALONG]).T
    return (w * offsets).sum(-2) / w.sum(-2)


def _natural_angles(model: HandModel):
    out = []
    for f in range(1, 6):
        base, middle, _ = hg.NATURAL_CURL[f]
        out.append((np.radians(base.get("z", 0.0)), np.radians(base["x"]), np.radians(middle["x"])))
    return np.array(out)


def _least_effort_pose(model: HandModel, tips, pitch, roll):
    """Wrist position and yaw that put the five pads on ``tips`` with the joint angles as
    close to the natural curl as possible (the rig as a stand-in for motion capture)."""
    natural = _natural_angles(model)
    w = np.sqrt(np.array(C.EFFORT_WEIGHTS))
    fingers = np.arange(5)

    def residuals(v):
        r = hg.euler_matrices(np.array([pitch, roll, v[3]]))
        local = model.to_local((tips - v[:3]) @ r, fingers)
        gamma, phi, theta, _ = model.angles(local, fingers)
        joints = ((np.stack([gamma, phi, theta], 1) - natural) * w).ravel()
        return np.append(joints, np.sqrt(C.EFFORT_WRIST_YAW) * v[3])

    r0 = hg.euler_matrices(np.array([pitch, roll, 0.0]))
    start = np.append((tips - model.rest_pads @ r0.T).mean(0), 0.0)
    return least_squares(residuals, start).x


@lru_cache(maxsize=8)
def _standard(size: HandSize):
    model = hand_model(size)
    poses = []
    for chord in C.STANDARD_CHORDS:
        tips = contact_points(model, chord, [1, 2, 3, 4, 5])
        pitch = float(eq6_pitch(tips, span_keys(model)))
        poses.append((tips, pitch))
    # Phi of eq. 7: the knuckle tilt of the standard poses d = 4 and d = 7 (roll 0).
    phi = float(np.mean([_knuckle_tilt(model, p) for _, p in poses[:2]]))
    rays, yaws = [], []
    for tips, pitch in poses:
        v = _least_effort_pose(model, tips, pitch, float(eq7_roll(model, pitch, phi)))
        rays.append(ray_yaw(tips, v[:3]))
        yaws.append(v[3])
    # One equation of eq. 5 per standard pose, plus sum(w) = 1: turning the whole hand
    # about the wrist turns every ray by the same angle, and eq. 5 must follow it. More
    # poses than weights, so least squares under that constraint (KKT system).
    a, y = np.array(rays), np.array(yaws)
    kkt = np.block([[2 * a.T @ a, np.ones((5, 1))], [np.ones((1, 5)), np.zeros((1, 1))]])
    weights = np.linalg.solve(kkt, np.append(2 * a.T @ y, 1.0))[:5]
    return weights, phi


def eq5_weights(size: HandSize) -> np.ndarray:
    """w_1..w_5 of eq. 5 for this hand size (solved once, see the module docstring)."""
    return _standard(size)[0]


def initial_pose(model: HandModel, size: HandSize, tips, instructed):
    """Wrist (position (n, 3), rotation (n, 3) radians) of 4.1.2-4.1.3 for chords with pad
    targets ``tips`` (n, 5, 3) and ``instructed`` (n, 5). In the paper's order: the
    position from the pads with the hand in its standard pose, not yet turned (4.1.2),
    then the orientation at that position (4.1.3). (Feeding the yaw back into the
    position does not settle: turning the hand moves the wrist so that the rays turn by
    as much again.)"""
    weights, phi = _standard(size)
    pitch = eq6_pitch(tips, span_keys(model))
    rot = np.stack([pitch, eq7_roll(model, pitch, phi), np.zeros_like(pitch)], -1)
    pos = wrist_position(model, tips, instructed, rot)
    rot[..., 2] = eq5_yaw(tips, pos, weights)[0]
    return pos, rot
