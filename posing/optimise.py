"""Optimisation of the key poses of one hand (paper section 5, eq. 12-16), with SLSQP.

The unknowns are the wrist positions P_i; the orientation is not free: c4 (eq. 16) says
Theta_i is the natural one of 4.1.3 for P_i (eq. 5-7) plus the fixed turn a crossover or
arpeggio added (``Problem.yaw_offset``). Eq. 12 is then a smooth function of the P_i
(norms smoothed as sqrt(d^2 + eps^2)) with an analytic gradient. Constraints:
  c1, c2 (eq. 13, 14): every instructed finger reaches its key within its joint limits,
      by the kinematic model of ``posing.kinematics`` (margins >= 0, analytic jacobian);
  c3 (eq. 15): bounds P_i0 - zeta .. P_i0 + zeta around the initial pose;
  the palm above the keys (not in the paper): the palm's lowest corner at least
      PALM_CLEARANCE above the key tops under it, a bound on the wrist's height that
      depends on the pitch and roll only (yaw turns the palm about the vertical), one
      more row of margins per chord.
The initial poses of section 4 are first brought within reach (``make_feasible``, by
moving the wrist with the orientation 4.1.3 gave it held, as a fixed turn); a
wide stretch that eq. 5-7's orientation leaves out of reach gets the smallest extra turn
and tilt that reaches it (``_stretch_turn``, kept fixed like a crossover's turn); where
a chord cannot be reached even so (a span beyond the hand) it is reported and keeps the
pose that breaks c1/c2 least, fixed. A long piece is then solved in overlapping windows
of ``WINDOW`` chords, each starting from the poses the previous window left, so time and
memory grow linearly with its length. Every solution is checked against all margins; a chord that
breaks one keeps its feasible initial pose, and a window never ends worse than it began.

Everything is in the right hand's frame (left hands are mirrored by the caller).
"""

import ctypes
import glob
import os
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np
import scipy
from scipy.optimize import minimize

from ..assets.hand_geometry import euler_matrices, palm_corners
from ..assets.keyboard import BLACK_KEY_FRONT_Y, BLACK_KEY_HEIGHT
from . import constants as C
from .kinematics import HandModel
from .wrist import eq5_yaw

# Margins (radians; 10 x metres) below -FEASIBLE_TOL count as broken. SLSQP meets
# constraints to about this; the margins already keep ANGLE_MARGIN (1 deg) and
# REACH_MARGIN (1 mm) inside the rig's limits, so those hold regardless.
FEASIBLE_TOL = 1e-4
_FD_STEP = np.sqrt(np.finfo(float).eps)  # scipy's finite-difference step (SLSQP's eps)
_FAR = 1.0  # a margin no constraint is near (the palm's columns but its first; no key under it)


def _scipy_openblas():
    here = os.path.dirname(os.path.dirname(scipy.__file__))
    for pattern in ("scipy.libs/libscipy_openblas*", "scipy/.dylibs/libscipy_openblas*"):
        for path in glob.glob(os.path.join(here, pattern)):
            try:
                lib = ctypes.CDLL(path)
                return lib.scipy_openblas_get_num_threads, lib.scipy_openblas_set_num_threads
            except (OSError, AttributeError):
                continue
    return None


_BLAS = _scipy_openblas()


@contextmanager
def single_threaded_blas():
    """SLSQP's subproblems are tiny matrices, for which OpenBLAS's threads only cost:
    on a busy 2-core machine they made the optimiser 4x slower. Restores the count."""
    if _BLAS is None:
        yield
        return
    get, set_ = _BLAS
    before = get()
    set_(1)
    try:
        yield
    finally:
        set_(before)


def palm_clearance(palm, pos, rot, matrices=None):
    """(k,) m: how far the palm's lowest corner (``palm``: hand_geometry.palm_corners) is
    above the key tops under it, the wrist at ``pos`` (k, 3) turned ``rot`` (k, 3; right
    hand's frame; ``matrices``: their euler_matrices, where the caller has them): a white
    key's top from PALM_FRONT before the keys' front, a black key's from their front on."""
    matrices = euler_matrices(rot) if matrices is None else matrices
    pts = np.einsum("kij,pj->kpi", matrices, palm) + pos[:, None]
    y = pts[..., 1]
    floor = np.where(y >= BLACK_KEY_FRONT_Y, BLACK_KEY_HEIGHT, np.where(y >= -C.PALM_FRONT, 0.0, -np.inf))
    return (pts[..., 2] - floor).min(1)


@dataclass
class Problem:
    model: HandModel
    tips: np.ndarray  # (n, 5, 3) pad targets
    instructed: np.ndarray  # (n, 5) bool
    pitch: np.ndarray  # (n,) radians, eq. 6
    roll: np.ndarray  # (n,) radians, eq. 7
    yaw_offset: np.ndarray  # (n,) radians, crossover / arpeggio turn
    weights: np.ndarray  # (5,) eq. 5

    held_yaw: np.ndarray | None = None  # (n,) a yaw held whatever the position (NaN: eq. 5's), or None
    # (n,) m: how much lower than PALM_CLEARANCE a palm may go (make_feasible; default 0)
    palm_slack: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self):
        self.rows, self.fingers = np.nonzero(self.instructed)  # one per (chord, instructed finger)
        self.palm = palm_corners(self.model.geometry.scale)
        if len(self.palm_slack) != len(self.tips):
            self.palm_slack = np.zeros(len(self.tips))

    def rotation(self, pos, idx):
        """c4: Euler rotations (k, 3) of chords ``idx`` at positions ``pos`` (k, 3), and
        the gradient of the yaw with respect to the position (k, 3)."""
        yaw, grad = eq5_yaw(self.tips[idx], pos, self.weights)
        yaw = yaw + self.yaw_offset[idx]
        if self.held_yaw is not None:
            held = ~np.isnan(self.held_yaw[idx])
            yaw = np.where(held, self.held_yaw[idx], yaw)
            grad = np.where(held[:, None], 0.0, grad)
        rot = np.empty((len(yaw), 3))
        rot[:, 0], rot[:, 1], rot[:, 2] = self.pitch[idx], self.roll[idx], yaw
        return rot, grad

    def palm_margins(self, pos, rot, matrices=None):
        """The palm's clearance above the keys less PALM_CLEARANCE (x 10, as a reach
        margin; at most _FAR) at wrist positions ``pos`` (k, 3) turned ``rot`` (k, 3;
        ``matrices``: their euler_matrices, where the caller has them): (k,); its gradient
        with respect to the position is 10 along z below _FAR (the key tops under the
        corners taken as fixed)."""
        return np.minimum(10 * (palm_clearance(self.palm, pos, rot, matrices) - C.PALM_CLEARANCE), _FAR)

    def margins(self, pos, idx, with_jac=True):
        """c1/c2 margins of chords ``idx`` (k,) at ``pos`` (k, 3): (rows (r,) into idx,
        values (r, 6), jacobian (r, 6, 3) with respect to that chord's position); the
        palm's margin (``palm_margins``) is one more row per chord, its value in the
        first column and _FAR in the others."""
        rot, ygrad = self.rotation(pos, idx)
        matrices = euler_matrices(rot)
        where, val, jac = self._finger_margins(pos, idx, rot, matrices, ygrad, with_jac)
        k = len(idx)
        pv = np.full((k, 6), _FAR)
        pv[:, 0] = np.minimum(self.palm_margins(pos, rot, matrices) + 10 * self.palm_slack[idx], _FAR)
        where, val = np.concatenate([where, np.arange(k)]), np.concatenate([val, pv])
        if not with_jac:
            return where, val, None
        pj = np.zeros((k, 6, 3))
        pj[:, 0, 2] = np.where(pv[:, 0] < _FAR, 10.0, 0.0)
        return where, val, np.concatenate([jac, pj])

    def _finger_margins(self, pos, idx, rot, matrices, ygrad, with_jac):
        if idx[-1] - idx[0] == len(idx) - 1:  # a window: its rows are one slice
            sel = slice(np.searchsorted(self.rows, idx[0]), np.searchsorted(self.rows, idx[-1], "right"))
        else:
            sel = np.isin(self.rows, idx)
        rows, fingers = self.rows[sel], self.fingers[sel]
        where = np.searchsorted(idx, rows)
        r = matrices[where]  # (r, 3, 3)
        t = self.tips[rows, fingers] - pos[where]
        q = np.einsum("rji,rj->ri", r, t)  # R^T (t - P): pad in the hand frame
        local = self.model.to_local(q, fingers)
        val, grad_local = self.model.margins(local, fingers, with_jac)
        if not with_jac:
            return where, val, None
        # d q / d P = -R^T + (dR/dyaw)^T (t - P) (d yaw / d P)^T
        cz, sz = np.cos(rot[where, 2]), np.sin(rot[where, 2])
        drz = np.zeros((len(rows), 3, 3))
        drz[:, 0, 0], drz[:, 0, 1], drz[:, 1, 0], drz[:, 1, 1] = -sz, -cz, cz, -sz
        rest = euler_matrices(np.stack([rot[where, 0], rot[where, 1], np.zeros(len(rows))], -1))
        dr = drz @ rest
        dq = -np.transpose(r, (0, 2, 1)) + np.einsum("rji,rj->ri", dr, t)[:, :, None] * ygrad[where][:, None, :]
        dlocal = np.einsum("rji,rjk->rik", self.model.axes[fingers], dq)
        return where, val, grad_local @ dlocal


def motion(pos, rot, w=C.ROTATION_WEIGHT):
    """Eq. 12 as reported: (translation cm, rotation deg, total) over a pose sequence."""
    if len(pos) < 2:
        return 0.0, 0.0, 0.0
    t = float(np.linalg.norm(np.diff(pos, axis=0) * 100, axis=1).sum())
    r = float(np.linalg.norm(np.degrees(np.diff(rot, axis=0)), axis=1).sum())
    return t, r, t + w * r


def _objective(problem: Problem, idx, origin, start, w):
    """Smoothed eq. 12 over chords ``idx`` and its gradient. The variables x (k*3,) are
    the positions in cm from ``origin`` (k, 3), so that steps, bounds and gradients are
    all of order one; ``start`` = (pos, rot) is the fixed pose before them, or None."""
    eps = C.SMOOTH_EPS

    def f(x):
        pos = origin + x.reshape(-1, 3) / 100
        rot, ygrad = problem.rotation(pos, idx)
        p_cm, r_deg = pos * 100, np.degrees(rot)
        jac = np.zeros_like(pos)
        if start is not None:
            p_cm = np.vstack([start[0] * 100, p_cm])
            r_deg = np.vstack([np.degrees(start[1]), r_deg])
        dp, dr = np.diff(p_cm, axis=0), np.diff(r_deg, axis=0)
        np_, nr = np.sqrt((dp * dp).sum(1) + eps**2), np.sqrt((dr * dr).sum(1) + eps**2)
        gp = dp / np_[:, None]  # d/d(cm of the later pose)
        gy = dr[:, 2] / nr * np.degrees(1.0) / 100  # via the yaw (pitch, roll are fixed)
        # Each difference pulls on its later pose (+) and its earlier pose (-).
        later = np.arange(0 if start is not None else 1, len(idx))
        jac[later] += gp + w * gy[:, None] * ygrad[later]
        earlier = later - 1
        ok = earlier >= 0
        jac[earlier[ok]] -= gp[ok] + w * gy[ok, None] * ygrad[earlier[ok]]
        return float(np_.sum() + w * nr.sum()), jac.ravel()

    return f


def _constraints(problem: Problem, idx, origin, free, x0=None, bound=None):
    """SLSQP inequality constraints c1/c2 of the chords ``idx`` where ``free``, in the
    variables of ``_objective``. Given the start ``x0`` and the bound (cm) on |x|, only
    the margins that could reach 0 inside the bounds are passed (first-order estimate,
    safety factor 3; most margins are far from their limits), since SLSQP's cost grows
    with the number of constraints; ``worst_margin`` checks all of them afterwards."""
    k = len(idx)

    cache: dict = {}

    def margins(x):
        # SLSQP asks for the values and the jacobian at the same point: compute once.
        key = x.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = problem.margins(origin + x.reshape(-1, 3) / 100, idx, True)
        return cache[key]

    where, val, grad = margins(np.zeros(k * 3) if x0 is None else np.asarray(x0, float))
    keep = np.repeat(free[where][:, None], 6, 1)
    if x0 is not None:
        reach = np.einsum("rcj,j->rc", np.abs(grad), 2 * np.asarray(bound)) / 100
        keep &= val - 3 * reach < 0
    keep = keep.ravel()

    def values(x):
        # Aim a little inside: SLSQP ends on active constraints up to ~1e-4 beyond them.
        return margins(x)[1].ravel()[keep] - 5 * FEASIBLE_TOL

    def jac(x):
        where, _, grad = margins(x)
        out = np.zeros((len(where), 6, k, 3))
        out[np.arange(len(where)), :, where, :] = grad / 100
        return out.reshape(len(where) * 6, k * 3)[keep]

    return {"type": "ineq", "fun": values, "jac": jac}, int(keep.sum())


def worst_margin(problem: Problem, pos, idx=None):
    """Smallest margin (c1/c2 and the palm's) per chord (k,) of chords ``idx`` (default
    all) at ``pos`` (k, 3)."""
    idx = np.arange(len(pos)) if idx is None else idx
    where, val, _ = problem.margins(pos, idx, with_jac=False)
    out = np.full(len(pos), np.inf)
    np.minimum.at(out, where, val.min(1))
    return out


def _nearest_feasible(problem: Problem, i, pos0):
    """SLSQP for one chord: the position nearest ``pos0`` where c1/c2 hold, or None."""
    idx = np.array([i])
    cons, _ = _constraints(problem, idx, pos0[None], np.ones(1, bool))
    res = minimize(
        lambda x: (float(x @ x), 2 * x),
        np.zeros(3),
        jac=True,
        method="SLSQP",
        constraints=[cons],
        options={"maxiter": 100, "ftol": 1e-8},
    )
    pos = pos0 + res.x / 100
    return pos if worst_margin(problem, pos[None], idx)[0] >= -FEASIBLE_TOL else None


def _levenberg_marquardt(problem: Problem, pos, idx, target, iterations):
    """Chords ``idx`` moved (in place in ``pos``) until their margins reach ``target``:
    Levenberg-Marquardt on the shortfalls, a 3 x 3 system per chord, all at once."""

    def cost(idx, p, with_jac=True):
        where, val, grad = problem.margins(p, idx, with_jac)
        short = np.minimum(val - target, 0.0)
        c = np.zeros(len(idx))
        np.add.at(c, where, (short**2).sum(1))
        return where, short, grad, c

    mu = np.full(len(idx), 1e-3)
    for _ in range(iterations):
        if not len(idx):
            break
        where, short, grad, c = cost(idx, pos[idx])
        jtj = np.zeros((len(idx), 3, 3))
        jtr = np.zeros((len(idx), 3))
        np.add.at(jtj, where, np.einsum("rci,rcj->rij", grad, grad))
        np.add.at(jtr, where, np.einsum("rci,rc->ri", grad, short))
        # at least a little relative to J^T J, so that it is not lost in rounding
        damp = mu + 1e-9 * np.trace(jtj, axis1=1, axis2=2)
        trial = pos[idx] - np.linalg.solve(jtj + damp[:, None, None] * np.eye(3), jtr[..., None])[..., 0]
        c_trial = cost(idx, trial, with_jac=False)[3]
        better = c_trial < c
        pos[idx[better]] = trial[better]
        mu = np.where(better, mu / 3, mu * 4)
        # Done: met, or stalled (LM's damping ran away, or less than 0.1% gained).
        left = (c_trial > 0) & (mu < 1e6) & ~(better & (c - c_trial < 1e-3 * c))
        idx, mu = idx[left], mu[left]


@single_threaded_blas()
def make_feasible(problem: Problem, pos0, iterations=200):
    """Initial poses brought within reach: the position near ``pos0`` where c1/c2 and
    the palm's margin hold (``_feasible``). A wide stretch may need the hand flat, its
    palm lower than PALM_CLEARANCE: such a chord is solved again from ``pos0`` without
    the palm's margin, then raised as far as its fingers still reach (``_raised``), and
    its palm may then be as low as that (``Problem.palm_slack``, which the optimisation
    keeps): the keys are played and the palm is as high as they let it. Returns
    (positions, infeasible (n,) bool)."""
    pos, infeasible = _feasible(problem, pos0, pos0.copy(), iterations)
    if infeasible.any():
        low = infeasible.copy()
        problem.palm_slack[low] = np.inf
        pos, infeasible = _feasible(problem, pos0, np.where(low[:, None], pos0, pos), iterations)
        _raised(problem, pos, np.flatnonzero(low))
        _higher_wrist(problem, pos, np.flatnonzero(low & ~infeasible & (problem.palm_slack > C.REACH_MARGIN)))
    return pos, infeasible


def _higher_wrist(problem: Problem, pos, idx):
    """Chords ``idx`` whose palm stays low (``_raised``) tried again with the palm's
    margin whole and the hand pitched up as well (the wrist higher, the fingers more
    curled: ``_stretch_turn`` with ``pitch``), kept where that reaches them (in place in
    ``pos``, their slack then 0)."""
    turns: dict = {}
    for i in idx:
        slack = problem.palm_slack[i]
        problem.palm_slack[i] = 0.0
        best = _stretch_turn(problem, i, pos[i], turns, pitch=True)
        if best is None:
            problem.palm_slack[i] = slack
        else:
            pos[i] = best


def _raised(problem: Problem, pos, idx, steps=20):
    """Chords ``idx`` (their palm's slack infinite) raised in place in ``pos`` towards
    the height their palm's margin asks for, as far as their fingers' margins hold
    (bisection on the height, from where they are if those hold there); their slack
    then what is left short of it."""
    if not len(idx):
        return
    rot = problem.rotation(pos[idx], idx)[0]
    need = np.maximum(-problem.palm_margins(pos[idx], rot) / 10, 0.0)  # metres up
    lo, hi = np.zeros(len(idx)), np.where(worst_margin(problem, pos[idx], idx) >= 0, need, 0.0)
    for _ in range(steps):
        mid = (lo + hi) / 2
        ok = worst_margin(problem, pos[idx] + mid[:, None] * np.array([0.0, 0.0, 1.0]), idx) >= 0
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    pos[idx, 2] += lo
    problem.palm_slack[idx] = need - lo + FEASIBLE_TOL / 10


def _feasible(problem: Problem, pos0, pos, iterations):
    """make_feasible's solve from ``pos`` (changed in place): first for all chords at
    once, Levenberg-Marquardt on the shortfalls, with each chord's yaw held as eq. 5
    gives it at ``pos`` (4.1.3 orientates the hand there; moving the wrist sideways
    would turn it by eq. 5 as well, often far): where that reaches, the turn is kept as
    a fixed offset (c4); the others again from ``pos0`` with eq. 5's yaw; the few
    chords left, one by one with SLSQP. Where no such position exists (a span the hand
    cannot reach) the chord keeps the position that breaks them least."""
    target = 1e-3  # aim a little inside, so the check has room
    idx = np.nonzero(worst_margin(problem, pos) < target)[0]
    if len(idx):
        yaw0 = problem.rotation(pos[idx], idx)[0][:, 2]
        held_yaw = np.full(len(pos), np.nan)
        held_yaw[idx] = yaw0
        held = replace(problem, held_yaw=held_yaw)  # the same arrays, the yaw held
        _levenberg_marquardt(held, pos, idx, target, iterations)
        reached = worst_margin(held, pos[idx], idx) >= -FEASIBLE_TOL
        kept = idx[reached]
        problem.yaw_offset[kept] += yaw0[reached] - problem.rotation(pos[kept], kept)[0][:, 2]
        pos[idx[~reached]] = pos0[idx[~reached]]
        _levenberg_marquardt(problem, pos, idx[~reached], target, iterations)
    worst = worst_margin(problem, pos)
    infeasible = worst < -FEASIBLE_TOL
    # Left well short, a chord is out of reach (LM has converged on its least shortfall);
    # just short, LM may only be slow along a constraint edge: SLSQP settles those.
    for i in np.nonzero(infeasible & (worst > -C.NEAR_FEASIBLE))[0]:
        best = _nearest_feasible(problem, i, pos0[i])
        if best is not None:
            pos[i], infeasible[i] = best, False
    # Still out of reach with the orientation of eq. 5-7: a wide stretch, for which the
    # hand turns and tilts (``_stretch_turn``), from where LM left it, else from the
    # initial pose and places near it (LM's end and the turn's depend on rounding);
    # what that cannot reach either is reported.
    turns: dict = {}  # chords of the same shape (seen from the wrist) take the same turn
    for i in np.nonzero(infeasible)[0]:
        for start in (pos[i], pos0[i], *(pos0[i] + np.array(d) for d in C.STRETCH_RESTARTS)):
            best = _stretch_turn(problem, i, start, turns)
            if best is not None:
                pos[i], infeasible[i] = best, False
                break
    return pos, infeasible


def forward_differences(values_at, x, lower, upper):
    """The jacobian (m, n) at ``x`` (n,) of a function given as ``values_at`` (k, n) ->
    (k, m), by forward differences as SLSQP takes it when given none (scipy's
    approx_derivative, 2-point, absolute step sqrt(eps), backwards where a step would
    cross a bound, ``x`` first clipped to the bounds), with the n + 1 points in one call."""
    x = np.clip(x, lower, upper)
    h = np.full(len(x), _FD_STEP)
    h = np.where((x + h < lower) | (x + h > upper), -h, h)
    points = np.tile(x, (len(x) + 1, 1))
    points[np.arange(1, len(x) + 1), np.arange(len(x))] = x + h
    f = values_at(points)
    return ((f[1:] - f[0]) / ((x + h) - x)[:, None]).T


def _copies(problem: Problem, i, k) -> Problem:
    """Chord ``i`` of ``problem``, ``k`` times: a Problem of its own (its yaw offsets and
    rolls the caller's to set), to evaluate several poses of one chord in one call."""
    rep = np.full(k, i)
    return Problem(
        problem.model,
        problem.tips[rep],
        problem.instructed[rep],
        problem.pitch[rep],
        problem.roll[rep],
        problem.yaw_offset[rep],
        problem.weights,
        None if problem.held_yaw is None else problem.held_yaw[rep],
        problem.palm_slack[rep],
    )


def _stretch_turn(problem: Problem, i, pos_i, turns, pitch=False):
    """The smallest extra turn (yaw, up to STRETCH_YAW) and tilt (roll, up to
    STRETCH_ROLL) with a wrist position near ``pos_i`` at which chord ``i`` is within
    reach. Eq. 5-7 give the orientation of the hand's usual poses; for a wide stretch
    (an octave or more between the thumb and the little finger, a sixth between the
    thumb and the index) pianists turn the hand towards the stretched finger and roll it
    onto the little-finger side, which eq. 5-7 do not do. On success the turn is kept
    in ``problem.yaw_offset`` and ``problem.roll`` (fixed from then on, like a
    crossover's turn, c4) and the position is returned; otherwise None, unchanged.
    ``turns`` caches the answer by the chord's shape relative to ``pos_i``: the margins
    depend only on that shape and the fixed angles, so a repeated (or transposed, same
    white/black pattern) chord reuses a turn found instead of solving again (checked
    there: the shape is rounded to 0.01 mm). A failure is cached only for the exact
    same targets, start and angles: the same solve from the same numbers fails the same
    way, so a chord out of reach struck again costs its solves once, while a shape
    equal only to 0.01 mm (or transposed) may still be reached from its own start.
    ``pitch``: the hand may pitch up as well (up to STRETCH_PITCH), the caller's ``turns``
    then its own."""
    idx = np.array([i])
    yaw0, roll0, pitch0 = float(problem.yaw_offset[i]), float(problem.roll[i]), float(problem.pitch[i])
    angles = (yaw0, roll0, pitch0)
    failed = ("failed", problem.tips[i].tobytes(), np.asarray(pos_i).tobytes(), problem.instructed[i].tobytes(), angles)
    if failed in turns:
        return None

    def turn(v):  # v: wrist offset (cm, 3), extra yaw and roll (and pitch) (degrees)
        problem.yaw_offset[i] = yaw0 + np.radians(v[3])
        problem.roll[i] = roll0 + np.radians(v[4])
        if pitch:
            problem.pitch[i] = pitch0 + np.radians(v[5])
        return pos_i + v[:3] / 100

    def restore():
        problem.yaw_offset[i], problem.roll[i], problem.pitch[i] = yaw0, roll0, pitch0

    shape = np.round((problem.tips[i] - pos_i) * 1e5).astype(np.int64)  # 0.01 mm
    key = (
        shape.tobytes(),
        problem.instructed[i].tobytes(),
        round(yaw0, 6),
        round(roll0, 6),
        round(float(problem.pitch[i]), 6),
    )
    if key in turns:  # a turn found for this shape; kept only where it reaches here too
        pos = turn(turns[key])
        if worst_margin(problem, pos[None], idx)[0] >= -FEASIBLE_TOL:
            return pos
        restore()

    def margins(v):
        pos = turn(v)
        return problem.margins(pos[None], idx, with_jac=False)[1].ravel() - 5 * FEASIBLE_TOL

    copies = _copies(problem, i, 7 if pitch else 6)  # the margins at v and a step in each, in one call

    def margins_at(vs):
        copies.yaw_offset[:] = yaw0 + np.radians(vs[:, 3])
        copies.roll[:] = roll0 + np.radians(vs[:, 4])
        if pitch:
            copies.pitch[:] = pitch0 + np.radians(vs[:, 5])
        _, val, _ = copies.margins(pos_i + vs[:, :3] / 100, np.arange(len(vs)), with_jac=False)
        fingers = len(val) - len(vs)  # each copy's finger rows, then the palm's rows
        per_copy = np.hstack([val[:fingers].reshape(len(vs), -1), val[fingers:]])
        return per_copy - 5 * FEASIBLE_TOL

    w = np.array([0.1, 0.1, 0.1, 1.0, 1.0, 1.0][: 6 if pitch else 5])
    bounds = [(None, None)] * 3 + [(-C.STRETCH_YAW, C.STRETCH_YAW), (-C.STRETCH_ROLL, C.STRETCH_ROLL)]
    if pitch:
        bounds.append((-C.STRETCH_PITCH, 0.0))
    lower = np.array([-np.inf if a is None else a for a, _ in bounds])
    upper = np.array([np.inf if b is None else b for _, b in bounds])
    best = None
    for start in (
        (0, 0),
        (C.STRETCH_YAW / 2, 0),
        (-C.STRETCH_YAW / 2, 0),
        (0, C.STRETCH_ROLL / 2),
        (0, -C.STRETCH_ROLL / 2),
    ):
        x0 = np.array([0.0, 0.0, 0.0, *start, *((-C.STRETCH_PITCH / 2,) if pitch else ())])
        res = minimize(
            lambda v: (float(w @ (v * v)), 2 * w * v),
            x0,
            jac=True,
            method="SLSQP",
            bounds=bounds,
            constraints=[
                {"type": "ineq", "fun": margins, "jac": lambda v: forward_differences(margins_at, v, lower, upper)}
            ],
            options={"maxiter": 100, "ftol": 1e-6},
        )
        v = res.x
        pos = turn(v)
        if worst_margin(problem, pos[None], idx)[0] >= -FEASIBLE_TOL and (
            best is None or w @ (v * v) < w @ (best * best)
        ):
            best = v
        if best is not None and not any(start):
            break  # the plain start found one: the nearest turn
    if best is None:
        restore()
        turns[failed] = None
        return None
    turns[key] = best
    return turn(best)


@single_threaded_blas()
def optimise(problem: Problem, pos0, fixed, w=C.ROTATION_WEIGHT, window=C.WINDOW, overlap=C.OVERLAP):
    """Eq. 12 under c1-c4 from the initial positions ``pos0`` (n, 3, within reach, see
    ``make_feasible``), window by window, each window starting from the last pose the
    previous one kept. ``fixed`` chords (the infeasible ones) stay where they are. A
    chord whose solution breaks c1/c2 keeps its initial pose, so the result meets them
    wherever the initial poses do."""
    n = len(pos0)
    pos = pos0.copy()
    bound = np.array(C.ZETA) * 100
    step = max(window - overlap, 1)
    s = 0
    while s < n:
        e = min(s + window, n)
        keep = e if e == n else s + step
        idx = np.arange(s, e)
        start = None
        if s > 0:
            start = (pos[s - 1 : s], problem.rotation(pos[s - 1 : s], np.array([s - 1]))[0])
        origin = pos0[idx]
        x0 = ((pos[idx] - origin) * 100).ravel()  # warm: the overlap as the last window left it
        free = ~fixed[idx]
        if not free.any():
            s = keep
            continue
        box = np.where(free[:, None], bound, 0.0).ravel()
        objective = _objective(problem, idx, origin, start, w)
        x = x0
        # First with the margins that could become active; if the solution breaks one
        # that was left out, once more with all of them, from there. Chords a pass leaves
        # out of reach go back to their start.
        for screen in (x0, None):
            cons, m = _constraints(problem, idx, origin, free, screen, bound)
            res = minimize(
                objective,
                x,
                jac=True,
                method="SLSQP",
                bounds=list(zip(-box, box)),
                constraints=[cons] if m else [],
                options={"maxiter": 100, "ftol": 1e-2},
            )
            x = np.clip(res.x, -box, box).reshape(-1, 3)
            bad = (worst_margin(problem, origin + x / 100, idx) < -FEASIBLE_TOL) & free
            x[bad] = x0.reshape(-1, 3)[bad]
            x = x.ravel()
            if not bad.any():
                break
        x = x.reshape(-1, 3)
        if objective(x.ravel())[0] > objective(x0)[0]:  # never worse than the start
            x = x0.reshape(-1, 3)
        pos[s:e] = origin + x / 100
        s = keep
    return pos
