"""Free fingertip targets kept reachable and above the keys, and the FK pose that reaches
a target (motion.finger_reach), checked against the rig's own forward kinematics
(assets.hand_geometry), not against the model that computed them."""

import numpy as np
import pytest

from piano_anim.assets import hand_geometry as hg
from piano_anim.assets import keyboard as kb
from piano_anim.assets.hand_geometry import euler_matrices
from piano_anim.assets.hand_size import hand_size
from piano_anim.motion import finger_reach as fr
from piano_anim.motion.constants import REACH_SLACK
from piano_anim.motion.keys import hover_floor, pad_floor
from piano_anim.posing.kinematics import hand_model, mirror_points, mirror_rotation, to_hand, to_world, wrist_frames
from piano_anim.posing.reach import in_workspace


def _wrists(n, rng, low=False):
    """Wrist poses above the middle of the keyboard, like the posing stage gives: a few
    cm in front of the keys, pitched and turned a little; ``low``: at or below the key
    tops, where much of a finger's workspace is inside the keys."""
    loc = np.column_stack(
        [
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(-0.11, -0.07, n),
            rng.uniform(-0.01, 0.01, n) if low else rng.uniform(0.01, 0.07, n),
        ]
    )
    rot = np.radians(np.column_stack([rng.uniform(-5, 10, n), rng.uniform(-5, 5, n), rng.uniform(-30, 30, n)]))
    return loc, rot


def _pad_world(f, angles_rad, loc, rot, side):
    """Pad of finger f posed with the rig channels ``angles_rad`` (bone -> (3,)), by
    hand_geometry's forward kinematics, in the keyboard frame."""
    geo = hg.hand_geometry(hand_size("M"), "R")
    names = [f"{hg.RIG_NAMES[f - 1]}.0{k}" for k in (1, 2, 3)]
    deg = [dict(zip("xyz", np.degrees(angles_rad[b]))) for b in names]
    if side == "L":  # the left hand's channels are the mirror image of the right's
        deg = [hg.mirror_angles(a) for a in deg]
    pad_hand = hg.forward_kinematics(geo.finger(f), deg)[-1]
    l, r = (mirror_points(loc), mirror_rotation(rot)) if side == "L" else (loc, rot)
    p = euler_matrices(r) @ pad_hand + l
    return mirror_points(p) if side == "L" else p, deg, geo.finger(f)


def _above_floor(p):
    """Pads HOVER_CLEARANCE above every key top (or the key slip) within PAD_MARGIN."""
    return p[..., 2] >= pad_floor(p[..., 0], p[..., 0], p[..., 1], p[..., 1]) - 1e-12


def _room(finger, loc, rot, side):
    """(n,) bool: the finger's workspace from each wrist has points above the keys."""
    l, r = wrist_frames(loc, rot, side)
    w = to_world(fr.workspace_grid(hand_size("M"), finger - 1)[None], l[:, None], r[:, None], side)  # (n, m, 3)
    return _above_floor(w).any(1)


def _in_workspace(out, finger, loc, rot, side):
    h = to_hand(out, *wrist_frames(loc, rot, side), side)
    return in_workspace(hand_model(hand_size("M")), finger - 1, h, 1e-4, REACH_SLACK)


@pytest.mark.parametrize("side", ["R", "L"])
@pytest.mark.parametrize("finger", [1, 2, 3, 4, 5])
def test_free_targets_end_up_reachable_and_above_the_keys(side, finger):
    rng = np.random.default_rng(finger + (10 if side == "L" else 0))
    n = 400
    loc, rot = _wrists(n, rng)
    # targets scattered around the keys, many out of reach, many inside the keys
    pos = loc + np.column_stack([rng.uniform(-0.12, 0.12, n), rng.uniform(0.0, 0.25, n), rng.uniform(-0.12, 0.02, n)])
    out = fr.reachable_above_keys(pos, finger, loc, rot, side, hand_size("M"))
    assert _above_floor(out).all()
    fk = fr.fk_angles(out, finger, loc, rot, side, hand_size("M"))
    misses = []
    for k in range(n):
        pad, deg, fg = _pad_world(finger, {b: v[k] for b, v in fk.items()}, loc[k], rot[k], side)
        assert hg.within_limits(fg, deg, tol_deg=1e-6)
        misses.append(np.linalg.norm(pad - out[k]))
    # FK puts the pad on the target wherever the workspace has room above the keys (a
    # wrist low enough for the whole workspace to be in the keys leaves it short)
    room = _room(finger, loc, rot, side)
    assert room.mean() > 0.9
    assert (np.array(misses)[room] < 1e-3).all()
    assert _in_workspace(out, finger, loc, rot, side)[room].all()


@pytest.mark.parametrize("side", ["R", "L"])
@pytest.mark.parametrize("finger", [1, 3, 5])
def test_reachable_targets_above_the_keys_stay_where_they_are(side, finger):
    rng = np.random.default_rng(finger)
    n, i = 2000, finger - 1
    loc, rot = _wrists(n, rng)
    model = hand_model(hand_size("M"))
    (g0, g1), (p0, p1), (d0, d1) = model.gamma_lim[i], model.phi_lim[i], model.d_lim[i]
    reach = d1 - fr.relaxed_slack(hand_size("M"), finger)  # a free thumb stays curled
    local = model.local_point(
        rng.uniform(g0, g1, n), rng.uniform(p0, p1, n), rng.uniform(d0, reach - 0.001, n), np.full(n, i)
    )
    hand_p = model.from_local(local, i)
    pos = to_world(hand_p, *wrist_frames(loc, rot, side), side)
    ok = _above_floor(pos) & (local[:, 1] > 0)  # above the keys, in front of the base
    assert ok.sum() > 100
    out = fr.reachable_above_keys(pos[ok], finger, loc[ok], rot[ok], side, hand_size("M"))
    assert np.abs(out - pos[ok]).max() < 1e-9


def test_a_low_wrist_lets_the_thumb_hang_in_front_of_the_keys_rather_than_into_them():
    rng = np.random.default_rng(5)
    loc, rot = _wrists(300, rng, low=True)
    pos = loc + np.array([0.0, 0.12, 0.0])  # on the keys, out of the thumb's reach
    out = fr.reachable_above_keys(pos, 1, loc, rot, "L", hand_size("M"))
    assert _above_floor(out).all()
    room = _room(1, loc, rot, "L")
    assert room.sum() > 50  # enough wrists whose thumb has room above the keys
    assert _in_workspace(out, 1, loc, rot, "L")[room].all()  # reachable wherever the workspace allows
    assert (out[room, 1] < 0).mean() > 0.1  # a good share in front of the keys, above the key slip


def test_the_floor_in_front_of_the_keys_is_the_key_slip():
    x = np.full(3, kb.key_centre_x(61))  # C#4
    y = np.array([-0.03, 0.01, kb.BLACK_KEY_FRONT_Y + 0.01])
    assert hover_floor(x, x, y, y).tolist() == [kb.KEY_SLIP_TOP_Z, 0.0, kb.BLACK_KEY_HEIGHT]
