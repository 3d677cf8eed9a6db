"""Finger reach of the rig's hand (``assets.hand_geometry``), vectorised with numpy.

Each finger is the rig's three-bone chain from its base (MCP; CMC for the thumb) to the
pad, with the last joint coupled to the middle one (``constants.DIP_PER_PIP``). Then a
pad target, seen from the base in the finger's rest axes (X flexion axis, Y along the
finger, Z palmar), fixes the three free angles in closed form:

    gamma = atan2(-l_x, l_y)          side-to-side (MCP z; thumb CMC z)
    d     = |l|                       fixes the middle flexion theta (PIP; thumb MCP)
    phi   = atan2(l_z, u) - alpha(d)  base flexion (MCP x; thumb CMC x), u = |(l_x, l_y)|

where alpha(d) is the angle of the pad below the proximal bone for the flexion that
gives distance d. Constraints c1 (joint ranges, eq. 13) and c2 (tip-base distance,
eq. 14) are then limits on gamma, phi and d. Everything is computed for the right hand;
the left hand is its mirror image (x negated, Euler y and z negated), so the caller
mirrors the left hand's targets and poses (``mirror_points``, ``mirror_rotation``).
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..assets import hand_geometry as hg
from ..assets.hand_geometry import euler_matrices
from ..assets.hand_size import HandSize, hand_size
from . import constants as C

_POLY_DEGREE = 8


def mirror_points(p):
    """Left hand <-> right hand: reflect x (works on any (..., 3) array)."""
    p = np.array(p, float)
    p[..., 0] *= -1
    return p


def mirror_rotation(rot):
    """Euler XYZ of the mirror-image pose: x unchanged, y and z negated."""
    r = np.array(rot, float)
    r[..., 1:] *= -1
    return r


def wrist_frames(loc, rot, side):
    """(location, rotation matrices) of wrist poses (..., 3) in the right-hand frame the
    model works in: a left hand's poses are mirrored."""
    if side == "L":
        loc, rot = mirror_points(loc), mirror_rotation(rot)
    return loc, euler_matrices(rot)


def to_hand(p, loc, r, side):
    """Keyboard-frame points (..., 3) into the hand frame of ``wrist_frames`` (loc, r)."""
    if side == "L":
        p = mirror_points(p)
    return np.einsum("...ji,...j->...i", r, p - loc)


def to_world(h, loc, r, side):
    """Hand-frame points (..., 3) back into the keyboard frame."""
    p = np.einsum("...ij,...j->...i", r, h) + loc
    return mirror_points(p) if side == "L" else p


def _planar(lengths, k, theta):
    """Pad relative to the base in the finger's (Y, Z) plane, base flexion 0."""
    l1, l2, l3 = lengths
    y = l1 + l2 * np.cos(theta) + l3 * np.cos((1 + k) * theta)
    z = l2 * np.sin(theta) + l3 * np.sin((1 + k) * theta)
    return y, z


@dataclass(frozen=True)
class HandModel:
    """The right hand of one size, as arrays over the five fingers (thumb first)."""

    geometry: hg.HandGeometry
    base: np.ndarray  # (5, 3) chain bases in the hand frame
    axes: np.ndarray  # (5, 3, 3) rest axes as columns (X flexion, Y along, Z palmar)
    gamma_lim: np.ndarray  # (5, 2) radians, with the margin
    phi_lim: np.ndarray  # (5, 2)
    d_lim: np.ndarray  # (5, 2) metres, with the margin
    alpha_poly: np.ndarray  # (5, deg+1) alpha(d) coefficients (highest first), d normalised
    theta_poly: np.ndarray  # (5, deg+1) theta(d)
    d_norm: np.ndarray  # (5, 2) d_max and half the range of sqrt(d_max - d), for the polynomials
    coupling: np.ndarray  # (5,) last joint / middle joint
    rest_pads: np.ndarray  # (5, 3) pads of the natural curl (the standard pose), hand frame

    def _poly(self, coef, d, fingers, derivative=True):
        # Polynomials in s = sqrt(d_max - d): near full extension d changes with the square
        # of the flexion, so angles are smooth in s but not in d.
        dmax, half = self.d_norm[fingers, 0], self.d_norm[fingers, 1]
        inside = dmax - d > 1e-8
        s = np.sqrt(np.where(inside, dmax - d, 1e-8))  # beyond full extension: held there
        x = s / half - 1
        c = coef[fingers]
        val = c[:, 0] * np.ones_like(x)
        der = np.zeros_like(x)
        for j in range(1, c.shape[1]):
            if derivative:
                der = der * x + val
            val = val * x + c[:, j]
        return val, np.where(inside, -der / (2 * s * half), 0.0) if derivative else None

    def alpha(self, d, fingers):
        """alpha(d): the angle of the pad below the proximal bone (radians) for the middle
        flexion that gives tip-base distance d (n,), for finger indices ``fingers`` (n,)."""
        return self._poly(self.alpha_poly, d, fingers, derivative=False)[0]

    def base_angles(self, local, fingers):
        """(gamma, phi, d, alpha) of pads at ``local`` (n, 3; base-relative, finger rest
        axes) for finger indices ``fingers`` (n,; 0 = thumb): ``angles`` without the
        middle flexion, and alpha(d) (phi + alpha is the pad's elevation from the base)."""
        lx, ly, lz = local[:, 0], local[:, 1], local[:, 2]
        u = np.hypot(lx, ly)
        d = np.sqrt(u * u + lz * lz)
        alpha = self.alpha(d, fingers)
        return np.arctan2(-lx, ly), np.arctan2(lz, u) - alpha, d, alpha

    def angles(self, local, fingers):
        """(gamma, phi, theta, d) of pads at ``local`` (n, 3; base-relative, finger rest
        axes) for finger indices ``fingers`` (n,; 0 = thumb), radians and metres."""
        gamma, phi, d, _ = self.base_angles(local, fingers)
        theta, _ = self._poly(self.theta_poly, d, fingers, derivative=False)
        return gamma, phi, theta, d

    def local_point(self, gamma, phi, d, fingers, alpha=None):
        """Base-relative pads (n, 3; finger rest axes) of side-to-side angle gamma, base
        flexion phi and tip-base distance d: the inverse of ``angles``. ``alpha``:
        alpha(d) where the caller has it already."""
        if alpha is None:
            alpha = self.alpha(d, fingers)
        beta = phi + alpha
        return d[:, None] * np.column_stack([-np.sin(gamma) * np.cos(beta), np.cos(gamma) * np.cos(beta), np.sin(beta)])

    def margins(self, local, fingers, with_grad=True):
        """c1 and c2 as margins that are >= 0 when met: (n, 6) = gamma - lo, hi - gamma,
        phi - lo, hi - phi, d - d_min, d_max - d (radians, and metres x 10 so one mm
        weighs like a few tenths of a degree), and their gradients (n, 6, 3) wrt local
        (None without ``with_grad``)."""
        lx, ly, lz = local[:, 0], local[:, 1], local[:, 2]
        u2 = lx * lx + ly * ly
        u = np.sqrt(u2)
        d = np.sqrt(u2 + lz * lz)
        alpha, dalpha = self._poly(self.alpha_poly, d, fingers, with_grad)
        gamma = np.arctan2(-lx, ly)
        beta = np.arctan2(lz, u)
        phi = beta - alpha
        gl, pl, dl = self.gamma_lim[fingers], self.phi_lim[fingers], self.d_lim[fingers]
        val = np.empty((len(fingers), 6))
        val[:, 0], val[:, 1] = gamma - gl[:, 0], gl[:, 1] - gamma
        val[:, 2], val[:, 3] = phi - pl[:, 0], pl[:, 1] - phi
        val[:, 4], val[:, 5] = 10 * (d - dl[:, 0]), 10 * (dl[:, 1] - d)
        if not with_grad:
            return val, None
        n = len(fingers)
        g_gamma = np.zeros((n, 3))
        g_gamma[:, 0], g_gamma[:, 1] = -ly / u2, lx / u2
        g_d = local / d[:, None]
        du = np.zeros((n, 3))
        du[:, 0], du[:, 1] = lx / u, ly / u
        g_beta = (u[:, None] * np.array([0.0, 0.0, 1.0]) - lz[:, None] * du) / (d * d)[:, None]
        g_phi = g_beta - dalpha[:, None] * g_d
        grad = np.empty((n, 6, 3))
        grad[:, 0], grad[:, 1], grad[:, 2], grad[:, 3] = g_gamma, -g_gamma, g_phi, -g_phi
        grad[:, 4], grad[:, 5] = 10 * g_d, -10 * g_d
        return val, grad

    def to_local(self, pads_hand, fingers):
        """Hand-frame pad positions (n, 3) -> base-relative, in each finger's rest axes."""
        r = pads_hand - self.base[fingers]
        return np.einsum("nij,ni->nj", self.axes[fingers], r)

    def from_local(self, local, i):
        """Base-relative pads (n, 3) of finger index i, in its rest axes -> hand frame:
        the inverse of ``to_local`` for one finger."""
        return self.base[i] + local @ self.axes[i].T

    def ik(self, finger, pad_hand):
        """Joint angles (three dicts of Euler degrees, right-hand convention, as
        ``assets.hand_geometry.forward_kinematics`` takes them) that put the pad of
        ``finger`` (1..5) at ``pad_hand`` (hand frame), by the coupled model."""
        i = np.array([finger - 1])
        local = self.to_local(np.asarray(pad_hand, float)[None], i)
        gamma, phi, theta, _ = (float(np.degrees(v[0])) for v in self.angles(local, i))
        last = theta * self.coupling[finger - 1]
        if finger == 1:
            return [{"x": phi, "y": 0.0, "z": gamma}, {"x": theta}, {"x": last}]
        return [{"x": phi, "z": gamma}, {"x": theta}, {"x": last}]


def _fit(finger: hg.FingerGeometry, k, theta_range):
    lo, hi = theta_range
    theta = np.radians(np.linspace(lo, hi, 400))
    y, z = _planar(finger.chain_lengths, k, theta)
    d = np.hypot(y, z)  # decreases with flexion
    half = np.sqrt(d.max() - d.min()) / 2
    x = np.sqrt(d.max() - d) / half - 1
    alpha = np.polyfit(x, np.arctan2(z, y), _POLY_DEGREE)
    th = np.polyfit(x, theta, _POLY_DEGREE)
    return (d.min(), d.max()), alpha, th, (d.max(), half)


@lru_cache(maxsize=8)
def hand_model(size: HandSize) -> HandModel:
    """The model of the right hand of ``size`` (an ``assets.hand_size.HandSize``)."""
    geo = hg.hand_geometry(size, "R")
    m = np.radians(C.ANGLE_MARGIN)
    bases, axes, gl, pl, dl, ap, tp, dn, cp, pads = ([] for _ in range(10))
    for f in geo.fingers:
        base_joint = f.joints[0].limits
        k = C.THUMB_IP_PER_MCP if f.finger == 1 else C.DIP_PER_PIP
        rng = C.THUMB_FLEX_RANGE if f.finger == 1 else C.FINGER_FLEX_RANGE
        (dmin, dmax), alpha, th, norm = _fit(f, k, rng)
        bases.append(f.base)
        axes.append(f.axes())
        gl.append(np.radians(base_joint["z"]) + [m, -m])
        pl.append(np.radians(base_joint["x"]) + [m, -m])
        dl.append((dmin + C.REACH_MARGIN, dmax - C.REACH_MARGIN))
        ap.append(alpha)
        tp.append(th)
        dn.append(norm)
        cp.append(k)
        pads.append(hg.forward_kinematics(f, hg.NATURAL_CURL[f.finger])[-1])
    arr = lambda v: np.array(v, float)  # noqa: E731
    return HandModel(
        geo, arr(bases), arr(axes), arr(gl), arr(pl), arr(dl), arr(ap), arr(tp), arr(dn), arr(cp), arr(pads)
    )


def key_pose_angles(pose, size) -> dict:
    """Joint angles of the instructed fingers of a ``posing.model.KeyPose``: finger ->
    three dicts of Euler degrees in that hand's own convention (left hands mirrored, see
    ``assets.hand_geometry``), as ``forward_kinematics`` and the rig take them."""
    model = hand_model(hand_size(size))
    loc, r = wrist_frames(np.array(pose.wrist.position), np.array(pose.wrist.rotation), pose.hand)
    tips = to_hand(np.array(pose.fingertips), loc, r, pose.hand)
    out = {}
    for f in range(1, 6):
        if pose.instructed[f - 1]:
            angles = model.ik(f, tips[f - 1])
            out[f] = [hg.mirror_angles(a) for a in angles] if pose.hand == "L" else angles
    return out
