"""What a finger can reach from the wrist as it is at each moment, by the posing stage's
model of the rig's hand (``posing.kinematics``): free fingertip targets kept inside the
finger's workspace and above the keys, and the FK pose that puts a pad on its target
(blended in by the rig where IK influence is below 1).

A target out of reach makes Blender's IK stretch the chain towards it: the pad ends up
short of it, below it, into the keys. A target pulled into reach may in turn come out
below the key tops (the finger's workspace, from a low or turned wrist, can lie partly
inside the keys); ``reachable_above_keys`` finds a point that is both.
"""

import numpy as np

from ..assets import hand_geometry as hg
from ..assets.hand_size import hand_size
from ..posing.kinematics import euler_matrices, hand_model, mirror_points, mirror_rotation
from . import constants as C
from .keys import hover_floor

# Where a target pulled into reach is below the key floor, the nearest point of a grid
# over the finger's workspace (side-to-side x base flexion x tip-base distance) that is
# above it is taken.
_GRID = (7, 9, 5)


def _direction(model, i, gamma, phi, d):
    """Base-relative points (n, 3; finger rest axes) of side-to-side angle gamma, base
    flexion phi and tip-base distance d (the inverse of ``HandModel.angles``)."""
    alpha, _ = model._poly(model.alpha_poly, d, np.full(len(d), i))
    beta = phi + alpha
    return d[:, None] * np.column_stack([-np.sin(gamma) * np.cos(beta), np.cos(gamma) * np.cos(beta), np.sin(beta)])


def into_workspace(model, i, hand_p):
    """Hand-frame pad targets of finger index i (n, 3) moved into the finger's workspace:
    side-to-side and base-flexion angles into their limits, tip-base distance into its
    range with REACH_SLACK from full extension; points already inside stay where they are."""
    fi = np.full(len(hand_p), i)
    local = model.to_local(hand_p, fi)
    gamma, phi, _theta, d = model.angles(local, fi)
    gl, pl, (dlo, dhi) = model.gamma_lim[i], model.phi_lim[i], model.d_lim[i]
    dhi = max(dlo, dhi - C.REACH_SLACK)
    g2, d2 = np.clip(gamma, *gl), np.clip(d, dlo, dhi)
    # keep the direction from the base where only the distance is clipped (pulled
    # straight towards the base), then the base flexion into its limits
    alpha, _ = model._poly(model.alpha_poly, d, fi)
    alpha2, _ = model._poly(model.alpha_poly, d2, fi)
    p2 = np.clip(phi + alpha - alpha2, *pl)
    moved = (g2 != gamma) | (p2 + alpha2 != phi + alpha) | (d2 != d)
    if not moved.any():
        return hand_p
    back = model.base[i] + _direction(model, i, g2, p2, d2) @ model.axes[i].T
    return np.where(moved[:, None], back, hand_p)


def _workspace_grid(model, i):
    """Hand-frame points (m, 3) spread over finger i's workspace (those the model's
    angles give back: a finger curled past the vertical has its pad behind its base,
    where ``HandModel.angles`` is not its inverse)."""
    (g0, g1), (p0, p1), (d0, d1) = model.gamma_lim[i], model.phi_lim[i], model.d_lim[i]
    d1 = max(d0, d1 - C.REACH_SLACK)
    g, p, d = np.meshgrid(np.linspace(g0, g1, _GRID[0]), np.linspace(p0, p1, _GRID[1]),
                          np.linspace(d0, d1, _GRID[2]), indexing="ij")
    pts = model.base[i] + _direction(model, i, g.ravel(), p.ravel(), d.ravel()) @ model.axes[i].T
    return pts[np.linalg.norm(into_workspace(model, i, pts) - pts, axis=1) < 1e-6]


def _frames(loc, rot, side):
    """Right-hand frames (location, rotation matrices) of wrist poses; the left hand is
    handled as the mirror image of a right one."""
    if side == "L":
        loc, rot = mirror_points(loc), mirror_rotation(rot)
    return loc, euler_matrices(rot)


def _to_hand(p, loc, r, side):
    if side == "L":
        p = mirror_points(p)
    return np.einsum("nji,nj->ni", r, p - loc)


def _to_world(h, loc, r, side):
    p = np.einsum("nij,nj->ni", r, h) + loc
    return mirror_points(p) if side == "L" else p


def point_floor(p):
    """Lowest height a free pad at p (n, 3) may have: HOVER_CLEARANCE above every key top
    (or the key slip in front of the keys) within PAD_MARGIN."""
    return hover_floor(p[:, 0], p[:, 0], p[:, 1], p[:, 1], C.PAD_MARGIN) + C.HOVER_CLEARANCE


def reachable_above_keys(pos, f, wrist_loc, wrist_rot, side, size):
    """Free targets of finger f (n, 3; keyboard frame) with the wrist at (n, 3) location /
    Euler rotation, moved into the finger's workspace and above the keys: the target
    pulled into reach, raised onto the key floor if it came out below it; where that is
    out of reach again (the workspace of a low or turned wrist lies partly inside the
    keys), the nearest point of the workspace grid above the floor."""
    model = hand_model(hand_size(size))
    i = f - 1
    loc, r = _frames(wrist_loc, wrist_rot, side)
    out = _to_world(into_workspace(model, i, _to_hand(pos, loc, r, side)), loc, r, side)
    out[:, 2] = np.maximum(out[:, 2], point_floor(out))
    h = _to_hand(out, loc, r, side)
    bad = np.flatnonzero(np.linalg.norm(into_workspace(model, i, h) - h, axis=1) > 1e-4)
    if len(bad):
        grid = _workspace_grid(model, i)  # (m, 3)
        for chunk in np.array_split(bad, max(1, len(bad) // 2000)):
            w = np.einsum("nij,mj->nmi", r[chunk], grid) + loc[chunk, None, :]
            if side == "L":
                w = mirror_points(w)
            above = w[..., 2] >= point_floor(w.reshape(-1, 3)).reshape(w.shape[:2])
            dist = np.where(above, np.linalg.norm(w - pos[chunk, None, :], axis=2), np.inf)
            best = np.argmin(dist, axis=1)
            found = np.isfinite(dist[np.arange(len(chunk)), best])
            out[chunk[found]] = w[found, best[found]]
    return out


def fk_angles(pos, f, wrist_loc, wrist_rot, side, size):
    """Euler angles (radians, the rig's XYZ channels in this hand's convention) of the
    three chain bones of finger f that put its pad on the targets ``pos`` (n, 3) with
    the wrist at (n, 3) location / rotation, by the coupled model, clamped into the
    joint limits: bone name (``thumb.01`` ...) -> (n, 3)."""
    model = hand_model(hand_size(size))
    i = f - 1
    loc, r = _frames(wrist_loc, wrist_rot, side)
    local = model.to_local(_to_hand(pos, loc, r, side), np.full(len(pos), i))
    gamma, phi, theta, _ = model.angles(local, np.full(len(pos), i))
    geo = model.geometry.finger(f)
    zs = np.zeros(len(pos))
    per_joint = ({"x": phi, "y": zs, "z": gamma}, {"x": theta}, {"x": theta * model.coupling[i]})
    sign = {"x": 1.0, "y": -1.0, "z": -1.0} if side == "L" else {"x": 1.0, "y": 1.0, "z": 1.0}
    out = {}
    for k, (joint, ang) in enumerate(zip(geo.joints, per_joint), start=1):
        cols = []
        for a in "xyz":
            if a in joint.limits and a in ang:
                lo, hi = np.radians(joint.limits[a])
                # limits are the right hand's; the left hand's y/z channels are mirrored
                v = np.clip(ang[a], lo, hi)
                cols.append(sign[a] * v)
            else:
                cols.append(zs)
        out[f"{hg.RIG_NAMES[i]}.0{k}"] = np.column_stack(cols)
    return out
