"""Is the performance played as a viewer would see it? Measured in the evaluated scene.

``evaluate_loaded(result, record)`` reads a scene ``performance.load`` animated (the
``LoadResult`` and its ``piano_performance.json`` record) and returns a ``FileReport``;
``evaluate_file(path)`` animates a MIDI file in an empty scene first; ``evaluate_blend(path)``
opens a saved scene (``piano-anim animate -o``) and reads its record from the file.
``scripts/evaluate_performance.py`` is the command line.

Sampling. The scene is evaluated with ``scene.frame_set(frame, subframe=...)`` on a grid
of ``subframes`` samples a frame (every ``grid_step`` frames) over the performance, and at
every note's onset and mid-note instant, and read back from the evaluated depsgraph:
fingertip pads (tail of each ``.03`` bone), the IK targets, the wrist and chain bones'
pose matrices, and every key's rotation about its hinge. A pad is taken into the frame a
key has at rest (by the key's evaluated rotation), so "on the key" means on its moving
top face. The hand meshes are hidden while sampling (they do not move the bones); the
palms are skinned here from the sampled bones. Times are seconds from the performance's
start; a note's interval is its ``start_s``..``end_s`` in the record (as played).

Definitions (the tolerances are the constants below):
  pad on key   at an instant: the note's key is down (its angle at least DOWN_SHARE of
               the press) and the planned finger's pad is on the key's top face: at most
               TOL_XY outside its outline (across or along) and within TOL_Z of its
               surface (above or below). Failure kinds, in this order: ``no finger`` (the
               plan gave none), ``key not down``, ``off key``, ``height``.
  onset        pad on key at the note's onset (``correct``; ``causes`` splits failures by
               whether the IK target was on the key: "IK short of an on-key target").
  mid-note     pad on key at the note's middle, or at its hold end if that comes first
               (never before the onset). Over all notes, and over the holdable ones
               (``mid_holdable_ok``: the notes the plan does not mark not holdable).
  hold         pad on key at every sample from the onset to the hold end: the note's end
               less RELEASE_ALLOWANCE (a release may begin 50 ms early), never before the
               onset. Share of notes held through, and share of the hold samples.
  not holdable a note the plan marks so (its record entry has a non-empty ``hold_reason``,
               and ``release_s``, when its key rises): its hold ends at ``release_s``
               (if earlier); counted apart (``not_holdable``) and left out of the hold
               share; its share of the notes is reported.
  key F1       on the grid samples (RoboPianist's per-frame key-press F1, Zakka et al.
               2023): a key is pressed when its angle passes PRESSED_SHARE of the press
               (about where a piano's damper lifts off the string). Exact: a true positive
               is a pressed key inside one of its notes' intervals [start, end), a false
               positive a pressed key outside them, a false negative an unpressed key
               inside one. With tolerance (TOL_F1, 50 ms, both ends, as mir_eval's onset
               tolerance and the shared check_scene.py): pressed keys within 50 ms of an
               interval count as true, only samples more than 50 ms inside one can be
               missed. precision = tp / (tp + fp), recall = tp / (tp + fn), F1 = 2 tp /
               (2 tp + fp + fn). Against the plan (``key_fn_plan``, exact and with
               tolerance): a note the plan marks as not holdable is due down only until
               its ``release_s`` (the notes counted apart, as the hold is).
  keys without note  samples of a key down (angle above KEY_DOWN_SHARE of the press)
               outside every note of its pitch widened by STRIKE_LEAD before the onset and
               RELEASE_LAG after the end.
  sink         samples of a pad more than TOL_SINK below the moving top face of a key,
               inside its outline; split into its own key (the key it plays, inside that
               note's window) and another key; the deepest.
  palm         the lowest point of each palm (the hand mesh's vertices carried mostly by
               the wrist and metacarpal bones, skinned from the sampled bone matrices as
               the Armature modifier does) above the key tops at rest under it; passes
               at MIN_PALM_CLEARANCE.
  spacing      the smallest distance between two pads of one hand (passes at
               MIN_TIP_DISTANCE), and between the hands.
  limits       samples of a chain joint outside its limits (assets.hand_geometry) by more
               than TOL_DEG, read as the evaluated local rotation relative to rest as XYZ
               Euler angles (of a split MCP: both its bones); the thumb's CMC, free about
               three axes, passes if inside them either so or as swing (x, z) + twist (y).
  keys moving alone  pairs of consecutive grid samples over which a key turns by more than
               MOVE_SHARE of the press while no pad of either hand is on it at either
               sample ("on": at most TOL_XY outside its outline and at most TOL_Z above its
               moving top, or inside it); counted as samples and as keys.
  anticipation for each fingered note, how long before its strike (the last sample at or
               before the onset at which its key is at rest, angle at most REST_SHARE of
               the press) the planned pad has been over its key without a break: inside
               its outline (TOL_XY) and not below its top (TOL_SINK), looked for back to
               LEAD_MAX or to the finger's previous onset; 0 where the pad is not over the
               key at the strike. The median over the notes is reported.
  smoothness   RMS jerk (m/s^3: the third derivative of position, by finite differences
               on the uniform grid) of the pads and of the wrist (the ``hand`` bone's
               head), in the world: the square root of Flash and Hogan's (1985)
               minimum-jerk cost per unit time (Hogan and Sternad 2009 compare it with
               dimensionless measures; on one piece the durations are the same, so RMS
               jerk compares runs of it).
  fast frames  whole frames at which a pad moves faster than FAST_FINGER_SPEED relative to
               its hand (in the wrist bone's frame, from the frame before), per hand.
  target jumps fingertip IK targets (the motion's curves) moving more than JUMP_DISTANCE
               within JUMP_TIME.
  fast turns   whole frames at which a hand (its wrist bone) turns faster than
               FAST_TURN_SPEED from the frame before, per hand.
"""

import json
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

TOL_XY = 0.002  # m, pad outside the key's top face (across / along)
TOL_Z = 0.002  # m, pad above / below the key's (moving) top surface
TOL_SINK = 0.002  # m, pad below the top face of a key, inside its outline
TOL_DEG = 1.0  # degrees beyond a joint limit
DOWN_SHARE = 0.98  # a key is down (for a note) from this share of press_angle
PRESSED_SHARE = 0.5  # key F1: pressed from this share of press_angle
KEY_DOWN_SHARE = 0.10  # keys without a note: down from this share of press_angle
REST_SHARE = 0.02  # anticipation: the key is at rest up to this share of press_angle
MOVE_SHARE = 0.01  # keys moving alone: a turn of more than this share between grid samples
STRIKE_LEAD = 0.060  # s: a key may start down this long before its note's onset
RELEASE_LAG = 0.080  # s: and be back up this long after the note's end
RELEASE_ALLOWANCE = 0.050  # s: a release may begin this long before a note's end
MIN_NOTE = 0.020  # s: a zero-length note still holds its key this long
TOL_F1 = 0.050  # s, key F1's tolerance at both ends of a note
LEAD_MAX = 1.0  # s, the longest anticipation looked for
MIN_SHARE = 0.995  # pad-on-key shares (onset, mid-note, hold) pass from here
MIN_PALM_CLEARANCE = 5.0  # mm
MIN_TIP_DISTANCE = 5.0  # mm
FAST_FINGER_SPEED = 1.0  # m/s, a pad relative to its hand
JUMP_DISTANCE, JUMP_TIME = 0.02, 0.002  # m within s
FAST_TURN_SPEED = 300.0  # deg/s
PALM_CHUNK = 1024  # samples skinned at once
EPS = 1e-6  # s: a sampled instant within this of a note's is that instant (frames are rounded to 1e-6)


@dataclass
class FileReport:
    path: str
    notes: int = 0
    correct: int = 0  # pad on key at the onset
    failures: dict = field(default_factory=dict)  # onset: kind -> count
    causes: dict = field(default_factory=dict)  # "IK short of an on-key target" / "target off the key" -> count
    failed_notes: list = field(default_factory=list)  # (kind, pitch, hand, finger, start_s, detail)
    max_offkey_mm: float = 0.0  # worst pad distance outside the top face at an onset
    max_height_mm: float = 0.0  # worst |pad z - pressed top| at an onset
    mid_ok: int = 0  # pad on key at mid-note
    mid_holdable_ok: int = 0  # of them, holdable notes
    hold_ok: int = 0  # holdable notes with the pad on the key at every hold sample
    hold_failures: dict = field(default_factory=dict)  # kind at the first failing sample -> notes
    failed_holds: list = field(default_factory=list)  # (kind, pitch, hand, finger, start_s, at_s, detail)
    hold_samples: int = 0  # (note, sample) pairs of the holdable notes' holds
    hold_samples_ok: int = 0
    not_holdable: int = 0  # notes the plan marks as not holdable
    not_holdable_reasons: dict = field(default_factory=dict)  # reason -> count
    key_tp: list = field(default_factory=lambda: [0, 0])  # grid samples: exact, with TOL_F1
    key_fp: list = field(default_factory=lambda: [0, 0])
    key_fn: list = field(default_factory=lambda: [0, 0])
    # as key_fn, not-holdable notes due until their release_s (None: not measured)
    key_fn_plan: list | None = None
    keys_without_note: int = 0  # (sample, key) pairs
    keys_without_note_pitches: list = field(default_factory=list)
    keys_moving_alone: int = 0  # (grid interval, key) pairs
    keys_moving_alone_pitches: list = field(default_factory=list)
    keys_moving_alone_at: list = field(default_factory=list)  # first few: (t, pitch)
    sink_samples: int = 0  # (sample, pad) with a sink
    sink_other_key: int = 0  # of them, into a key the finger is not playing
    sink_target_too: int = 0  # of them, with the IK target in the key as well (else: IK short of it)
    max_sink_mm: float = 0.0
    sinks: list = field(default_factory=list)  # first few: (t, hand, finger, pitch, depth mm)
    limit_samples: int = 0  # (sample, joint) outside the limits
    max_limit_excess_deg: float = 0.0
    limit_worst: str = ""
    min_tip_distance_mm: float = float("inf")  # two pads of one hand
    min_tip_pair: str = ""
    min_between_hands_mm: float = float("inf")
    min_palm_clearance_mm: float = float("inf")  # lowest palm point above the key tops under it
    min_palm_at: str = ""  # its hand and time
    leads_ms: list = field(default_factory=list)  # anticipation of every fingered note
    jerk_tip_sq: float = 0.0  # sum of squared jerk (m^2/s^6) over grid samples and pads
    jerk_tip_n: int = 0
    jerk_wrist_sq: float = 0.0
    jerk_wrist_n: int = 0
    fast_frames: int = 0
    target_jumps: int = 0
    fast_turns: int = 0
    samples: int = 0
    grid_samples: int = 0
    released_early: int = 0  # keys that start rising before their note's end (the motion's own count)
    seconds: dict = field(default_factory=dict)

    @property
    def share(self) -> float:
        return self.correct / self.notes if self.notes else 1.0

    @property
    def holdable(self) -> int:
        return self.notes - self.not_holdable

    def figures(self) -> dict:
        """The derived figures (shares, F1, medians) the tables and the JSON show."""
        return figures([self])


def _ratio(a, b):
    return a / b if b else 1.0


def figures(reports) -> dict:
    """Derived figures of one report or of several together (counts summed, extremes
    taken, shares and F1 from the summed counts, the median lead over all notes)."""
    n = sum(r.notes for r in reports)
    holdable = sum(r.holdable for r in reports)
    tp, fp, fn = (np.sum([getattr(r, k) for r in reports], axis=0) for k in ("key_tp", "key_fp", "key_fn"))
    leads = np.concatenate([np.asarray(r.leads_ms, float) for r in reports] + [np.zeros(0)])
    out = {
        "onset_share": _ratio(sum(r.correct for r in reports), n),
        "mid_share": _ratio(sum(r.mid_ok for r in reports), n),
        "mid_holdable_share": _ratio(sum(r.mid_holdable_ok for r in reports), holdable),
        "hold_share": _ratio(sum(r.hold_ok for r in reports), holdable),
        "hold_sample_share": _ratio(sum(r.hold_samples_ok for r in reports), sum(r.hold_samples for r in reports)),
        "not_holdable_share": _ratio(sum(r.not_holdable for r in reports), n) if n else 0.0,
        "median_lead_ms": float(np.median(leads)) if len(leads) else 0.0,
        "jerk_tip_rms": float(np.sqrt(_ratio(sum(r.jerk_tip_sq for r in reports), sum(r.jerk_tip_n for r in reports)))),
        "jerk_wrist_rms": float(
            np.sqrt(_ratio(sum(r.jerk_wrist_sq for r in reports), sum(r.jerk_wrist_n for r in reports)))
        ),
    }
    for k, name in enumerate(("exact", "50ms")):
        out[f"key_precision_{name}"] = _ratio(tp[k], tp[k] + fp[k])
        out[f"key_recall_{name}"] = _ratio(tp[k], tp[k] + fn[k])
        out[f"key_f1_{name}"] = _ratio(2 * tp[k], 2 * tp[k] + fp[k] + fn[k])
    plan = [r.key_fn_plan for r in reports]
    fn_plan = np.sum(plan, axis=0) if None not in plan else np.full(2, np.nan)
    for k, name in enumerate(("exact", "50ms")):
        out[f"key_recall_{name}_plan"] = _ratio(tp[k], tp[k] + fn_plan[k])
        out[f"key_f1_{name}_plan"] = _ratio(2 * tp[k], 2 * tp[k] + fp[k] + fn_plan[k])
    return out


# --- geometry of the keys (keyboard frame, key at rest) --------------------------------
def _key_tables():
    from ..assets import keyboard as kb

    pitches = np.arange(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1)
    # rectangles of the top face: (x0, x1, y0, y1) front and back part
    rects = np.array([kb.key_top_rects(int(p)) for p in pitches], float)
    top = np.where(kb.is_black(pitches), kb.BLACK_KEY_HEIGHT, 0.0)
    return pitches, rects, top


def _outside(q, rects):
    """Distance (m) of points q (..., 3) outside the union of two rectangles (..., 2, 4)."""
    d = []
    for r in (rects[..., 0, :], rects[..., 1, :]):
        dx = np.maximum(np.maximum(r[..., 0] - q[..., 0], q[..., 0] - r[..., 1]), 0.0)
        dy = np.maximum(np.maximum(r[..., 2] - q[..., 1], q[..., 1] - r[..., 3]), 0.0)
        d.append(np.hypot(dx, dy))
    return np.minimum(d[0], d[1])


def _to_key_rest(p, angle, hinge):
    """Points p (..., 3) into the frame of a key at rest, the key turned by ``angle``
    (...) about +x through ``hinge`` (..., 3): q = hinge + Rx(-angle) (p - hinge)."""
    v = p - hinge
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([v[..., 0], c * v[..., 1] + s * v[..., 2], -s * v[..., 1] + c * v[..., 2]], -1) + hinge


def _against_top(p, angle, hinge, rects, top):
    """Points p (..., 3) against the top face of keys turned by ``angle`` (...) about
    ``hinge`` (..., 3), the face at rest given by ``rects`` (..., 2, 4) and ``top`` (...)
    (of _key_tables): the points in the keys' rest frame, their distance outside the top
    face's outline and their height above it (negative below)."""
    q = _to_key_rest(p, angle, hinge)
    return q, _outside(q, rects), q[..., 2] - top


# --- rotations ---------------------------------------------------------------------------
def _quat(r):
    """Rotation matrices (..., 3, 3) -> unit quaternions (..., 4) w x y z."""
    m = r
    w = np.sqrt(np.maximum(0.0, 1 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2])) / 2
    x = np.sqrt(np.maximum(0.0, 1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2])) / 2
    y = np.sqrt(np.maximum(0.0, 1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2])) / 2
    z = np.sqrt(np.maximum(0.0, 1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2])) / 2
    x = np.copysign(x, m[..., 2, 1] - m[..., 1, 2])
    y = np.copysign(y, m[..., 0, 2] - m[..., 2, 0])
    z = np.copysign(z, m[..., 1, 0] - m[..., 0, 1])
    q = np.stack([w, x, y, z], -1)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def euler_xyz_deg(r):
    """Blender XYZ Euler (R = Rz Ry Rx) of rotation matrices (..., 3, 3), degrees (..., 3)."""
    x = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    y = np.arcsin(np.clip(-r[..., 2, 0], -1, 1))
    z = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.degrees(np.stack([x, y, z], -1))


def swing_twist_deg(r):
    """(swing x, twist y, swing z) in degrees: twist about the bone's Y axis, the swing
    (rotation about an axis in the X-Z plane) as a rotation vector."""
    q = _quat(r)
    w, y = q[..., 0], q[..., 2]
    n = np.hypot(w, y)
    n = np.where(n < 1e-12, 1.0, n)
    tw, ty = w / n, y / n
    # swing = q * conj(twist), twist = (tw, 0, ty, 0)
    qw, qx, qy, qz = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    sw = qw * tw + qy * ty
    sx = qx * tw - qz * ty
    sz = qz * tw + qx * ty
    sin_half = np.hypot(sx, sz)
    ang = 2 * np.arctan2(sin_half, sw)
    scale = np.where(sin_half < 1e-12, 2.0, ang / np.where(sin_half < 1e-12, 1.0, sin_half))
    twist = 2 * np.arctan2(ty, tw)
    twist = (twist + np.pi) % (2 * np.pi) - np.pi
    return np.degrees(np.stack([sx * scale, twist, sz * scale], -1))


def _turn_deg(r0, r1):
    """Angle (degrees) of the rotation between rotation matrices r0 and r1 (..., 3, 3)."""
    c = (np.einsum("...ij,...ij->...", r0, r1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


# --- sampling the evaluated scene -----------------------------------------------------
class _Sampler:
    """Reads pads, IK targets, the wrist's and chain bones' matrices and key angles of
    ``samples`` evaluated scenes (the keys' hinges once: a key turns about its origin,
    which does not move). ``read`` stores one sample's arrays (of the bones the checks
    use only); ``hand`` and ``wrist`` turn them into world points and rotations."""

    def __init__(self, objs, dg, pitches, samples):
        from .hand_rig import joint_parent

        self.sides = [s for s in ("R", "L") if s in objs.hands]
        self.rigs = {s: objs.hands[s] for s in self.sides}
        self.keys = [objs.piano.keys[int(p)] for p in pitches]
        self.hinges = np.array([k.evaluated_get(dg).matrix_world.translation for k in self.keys])
        # the keys' world matrices come from one foreach_get over the collection (after
        # frame_set the objects hold the evaluated transforms): their rows in it
        self.objects = objs.collection.objects
        names = [o.name for o in self.objects]
        self.key_rows = np.array([names.index(k.name) for k in self.keys])
        self._key_buf = np.empty(len(names) * 16, np.float32)
        self.angles = np.zeros((samples, len(self.keys)))
        # per hand: the bones kept (indices into pose.bones), and in that list the tips
        # (fingers 1-5), the IK targets, the wrist and the chain bones with their parents
        self.keep, self.tip_idx, self.target_idx, self.wrist_idx, self.chain = {}, {}, {}, {}, {}
        self.world, self.mats, self.tails, self.palm, self._buf = {}, {}, {}, {}, {}
        for s, rig in self.rigs.items():
            names = [b.name for b in rig.armature.pose.bones]
            keep: list[int] = []

            def at(name, keep=keep, names=names):
                i = names.index(name)
                if i not in keep:
                    keep.append(i)
                return keep.index(i)

            self.tip_idx[s] = [at(rig.tip_bone(f)) for f in range(1, 6)]
            self.target_idx[s] = [at(rig.ik_target(f)) for f in range(1, 6)]
            self.wrist_idx[s] = at(rig.wrist)
            chain = []
            for f in range(1, 6):
                spec = rig.geometry.finger(f)
                for joint, bone in zip(spec.joints, rig.chain(f)):
                    pb = rig.armature.pose.bones[bone]
                    above = joint_parent(pb)
                    rest = np.array(pb.bone.matrix_local)[:3, :3]
                    prest = np.array(above.bone.matrix_local)[:3, :3]
                    chain.append((f, joint, bone, at(bone), at(above.name), prest.T @ rest))
            self.chain[s] = chain
            palm = _palm_skin(objs.meshes.get(s), rig.armature, names)
            if palm is not None:
                palm = ([at(names[b]) for b in palm[0]], *palm[1:])
            self.palm[s] = palm
            self.keep[s] = np.array(keep)
            n = len(names)
            self._buf[s] = (np.empty(n * 16, np.float32), np.empty(n * 3, np.float32))
            self.world[s] = np.zeros((samples, 4, 4))  # the armature's matrix_world
            self.mats[s] = np.zeros((samples, len(keep), 4, 4), np.float32)  # pose matrices (row-major)
            self.tails[s] = np.zeros((samples, 5, 3), np.float32)  # of the tips

    def read(self, dg, k):
        """Sample ``k`` from the evaluated depsgraph ``dg``."""
        for s, rig in self.rigs.items():
            ev = rig.armature.evaluated_get(dg)
            mats, tails = self._buf[s]
            self.world[s][k] = np.array(ev.matrix_world)
            ev.pose.bones.foreach_get("matrix", mats)
            ev.pose.bones.foreach_get("tail", tails)
            keep = self.keep[s]
            self.mats[s][k] = mats.reshape(-1, 4, 4)[keep].transpose(0, 2, 1)
            self.tails[s][k] = tails.reshape(-1, 3)[keep[self.tip_idx[s]]]
        self.objects.foreach_get("matrix_world", self._key_buf)
        m = self._key_buf.reshape(-1, 4, 4)[self.key_rows].astype(float)  # column-major: m[i, col, row]
        self.angles[k] = np.arctan2(m[:, 1, 2], m[:, 1, 1])

    def palm_points(self, s, rows):
        """Hand ``s``'s palm vertices in the world (len(rows), V, 3) at samples ``rows``
        (None without a mesh): linear blend skinning with the sampled pose matrices."""
        if self.palm[s] is None:
            return None
        bones, weights, local = self.palm[s]
        w = self.world[s][rows]
        mats = self.mats[s][rows][:, bones].astype(float)
        skin = np.einsum("vb,sbij,bvj->svi", weights, mats, local, optimize=True)
        return np.einsum("sij,svj->svi", w[:, :3, :3], skin[..., :3]) + w[:, None, :3, 3]

    def hand(self, s):
        """Of every sample, hand ``s``: pads (S, 5, 3) and IK targets (S, 5, 3) in the world
        (tails of the tip bones, heads = pose-matrix translations of the targets) and the
        chain joints' local rotations relative to rest (S, J, 3, 3)."""
        w = self.world[s]
        mats = self.mats[s]
        wr, wt = w[:, :3, :3].transpose(0, 2, 1), w[:, None, :3, 3]
        tips = self.tails[s].astype(float) @ wr + wt
        targets = mats[:, self.target_idx[s]][..., :3, 3].astype(float) @ wr + wt
        r = mats[:, :, :3, :3].astype(float)
        chain = self.chain[s]
        bi = [c[3] for c in chain]
        pi = [c[4] for c in chain]
        rel_t = np.array([c[5] for c in chain]).transpose(0, 2, 1)
        rots = rel_t @ r[:, pi].transpose(0, 1, 3, 2) @ r[:, bi]
        return tips, targets, rots

    def wrist(self, s):
        """Of every sample, hand ``s``'s wrist bone in the world: (S, 4, 4)."""
        return self.world[s] @ self.mats[s][:, self.wrist_idx[s]].astype(float)


def _palm_skin(mesh, armature, bone_names):
    """(bone indices (B,), weights (V, B), the rest points in each bone's rest frame
    (B, V, 4)) of the vertices of ``mesh`` carried mostly (over half) by bones that are
    not a finger's nor the arm's, or None: a sample's pose matrices (armature space)
    then skin them."""
    if mesh is None:
        return None
    from ..assets.hand_geometry import RIG_NAMES
    from .hand_rig import ARM_BONES

    groups = {vg.index: vg.name for vg in mesh.vertex_groups if vg.name in bone_names}
    cols = sorted(set(groups.values()))
    col = {n: i for i, n in enumerate(cols)}
    to_arm = np.linalg.inv(np.array(armature.matrix_world)) @ np.array(mesh.matrix_world)
    rows, pts = [], []
    for v in mesh.data.vertices:
        w = np.zeros(len(cols))
        for g in v.groups:
            if g.group in groups:
                w[col[groups[g.group]]] += g.weight
        other = sum(w[i] for n, i in col.items() if n.startswith(RIG_NAMES + ARM_BONES))
        if w.sum() > 0 and other < 0.5 * w.sum():
            rows.append(w / w.sum())
            pts.append(to_arm @ np.append(np.array(v.co), 1.0))
    if not rows:
        return None
    bones = np.array([bone_names.index(n) for n in cols])
    rest_inv = np.linalg.inv(np.array([np.array(armature.data.bones[n].matrix_local) for n in cols]))
    return bones, np.array(rows), np.einsum("bjk,vk->bvj", rest_inv, np.array(pts))


def _hide_meshes(objs, hide):
    for m in objs.meshes.values():
        m.hide_viewport = hide


def _spans(t, lo, hi, right=True):
    """Rows of ``t`` (sorted) in [lo, hi] (``right``) or [lo, hi) per interval: (interval
    index, row) pairs as two flat arrays."""
    a = np.searchsorted(t, lo, "left")
    b = np.searchsorted(t, hi, "right" if right else "left")
    count = np.maximum(b - a, 0)
    which = np.repeat(np.arange(len(lo)), count)
    start = np.repeat(a - np.cumsum(count) + count, count)
    return which, start + np.arange(count.sum())


def _mark(shape, which_key, rows):
    m = np.zeros(shape, bool)
    m[rows, which_key] = True
    return m


# --- the measures ----------------------------------------------------------------------
class _Scene:
    """The sampled arrays one evaluation's measures read."""

    def __init__(self, sampler, frames, t, grid, pitches, rects, top):
        self.sampler, self.frames, self.t, self.grid = sampler, frames, t, grid
        self.sides = sampler.sides
        self.angles, self.hinges = sampler.angles, sampler.hinges
        self.pitches, self.rects, self.top = pitches, rects, top
        S = len(t)
        self.tips = np.zeros((len(self.sides), S, 5, 3))
        self.targets = np.zeros((len(self.sides), S, 5, 3))  # IK targets (where motion put the pads)
        self.rots = {}
        for si, s in enumerate(self.sides):
            self.tips[si], self.targets[si], self.rots[s] = sampler.hand(s)

    def against(self, si, finger, rows, keys, points=None):
        """Pads of finger 1..5 of hand ``si`` (or ``points``, (n, 3)) at ``rows`` against
        keys ``keys`` (index arrays of equal length): (rest-frame points, outside, height)."""
        p = self.tips[si, rows, finger - 1] if points is None else points
        return _against_top(p, self.angles[rows, keys], self.hinges[keys], self.rects[keys], self.top[keys])

    def near_keys(self, si, f):
        """For every sample, the four keys nearest pad ``f`` (0-4) of hand ``si`` across the
        keyboard, (S, 4), and the pad against them: (outside, height) (S, 4)."""
        from ..assets import keyboard as kb

        centres = kb.key_centre_x(self.pitches)
        order = np.argsort(centres)
        pad = self.tips[si, :, f]
        j = np.searchsorted(centres[order], pad[:, 0])
        cand = np.stack([order[np.clip(j + d, 0, len(order) - 1)] for d in (-2, -1, 0, 1)], 1)
        key = (self.angles[np.arange(len(pad))[:, None], cand], self.hinges[cand], self.rects[cand], self.top[cand])
        _, out, height = _against_top(pad[:, None, :], *key)
        return cand, key, out, height


def _on_key(scene, notes, hand_of, rows, pidx):
    """Pad on key for (note index, sample row) pairs: (kind codes (0 ok, 1 key not down,
    2 off key, 3 height), outside (m), height (m), target on key)."""
    from ..assets import keyboard as kb

    press = kb.KEY_PRESS_ANGLE
    which, r = rows
    out = np.zeros(len(r))
    dz = np.zeros(len(r))
    target_ok = np.zeros(len(r), bool)
    keys = np.array([pidx[int(n["pitch"])] for n in notes], int)
    fingers = np.array([int(n["finger"]) for n in notes], int)
    for si in range(len(scene.sides)):
        for f in range(1, 6):
            sel = np.flatnonzero((hand_of[which] == si) & (fingers[which] == f))
            if not len(sel):
                continue
            k, rr = keys[which[sel]], r[sel]
            _, o, h = scene.against(si, f, rr, k)
            _, to, th = scene.against(si, f, rr, k, scene.targets[si, rr, f - 1])
            out[sel], dz[sel] = o, h
            target_ok[sel] = (to <= TOL_XY) & (np.abs(th) <= TOL_Z)
    a = scene.angles[r, keys[which]]
    kind = np.where(np.abs(dz) > TOL_Z, 3, 0)
    kind = np.where(out > TOL_XY, 2, kind)
    kind = np.where(a < DOWN_SHARE * press, 1, kind)
    return kind, out, dz, target_ok


KINDS = ("ok", "key not down", "off key", "height")


def _planned_end(n):
    """A record note's end as the plan plays it: its ``release_s`` (when its key rises) if
    the plan marks it as not holdable and that comes first, else its end."""
    e = float(n["end_s"])
    if n.get("hold_reason") and n.get("release_s") is not None:
        return min(e, float(n["release_s"]))
    return e


def _hold_window(n):
    """(end of the hold, reason or "") of a record note: its planned end (_planned_end), at
    most its end less RELEASE_ALLOWANCE; never before the onset."""
    s, e = float(n["start_s"]), float(n["end_s"])
    return max(min(e - RELEASE_ALLOWANCE, _planned_end(n)), s), str(n.get("hold_reason") or "")


def _check_notes(rep, scene, notes, pidx, keep_notes):
    """Onset, mid-note and hold."""
    from ..assets import keyboard as kb

    t = scene.t
    S = len(t)
    hand_of = np.array([scene.sides.index(n["hand"]) if n["hand"] in scene.sides else -1 for n in notes], int)
    fingered = np.array([int(n["finger"]) in range(1, 6) for n in notes], bool) & (hand_of >= 0)
    start = np.array([float(n["start_s"]) for n in notes])
    end = np.array([float(n["end_s"]) for n in notes])
    hold = [_hold_window(n) for n in notes]
    hold_end = np.array([h[0] for h in hold])
    reasons = [h[1] for h in hold]
    for r in reasons:
        if r:
            rep.not_holdable_reasons[r] = rep.not_holdable_reasons.get(r, 0) + 1
    rep.not_holdable = sum(1 for r in reasons if r)
    rep.failures = {}
    if not fingered.all():
        rep.failures["no finger"] = int((~fingered).sum())
        for i in np.flatnonzero(~fingered)[:keep_notes]:
            n = notes[i]
            rep.failed_notes.append(("no finger", kb.pitch_name(int(n["pitch"])), n["hand"], 0, n["start_s"], ""))
    fi = np.flatnonzero(fingered)
    if not len(fi):
        return
    onset_row = np.minimum(np.searchsorted(t, start - EPS), S - 1)
    mid_row = np.minimum(np.searchsorted(t, _mid_times(start, end) - EPS), S - 1)

    # onsets
    kind, out, dz, target_ok = _on_key(scene, notes, hand_of, (fi, onset_row[fi]), pidx)
    rep.correct = int((kind == 0).sum())
    rep.max_offkey_mm = max(rep.max_offkey_mm, float(out.max()) * 1e3)
    rep.max_height_mm = max(rep.max_height_mm, float(np.abs(dz).max()) * 1e3)
    press = kb.KEY_PRESS_ANGLE
    for j in np.flatnonzero(kind):
        i = fi[j]
        n, name = notes[i], KINDS[kind[j]]
        rep.failures[name] = rep.failures.get(name, 0) + 1
        cause = "IK short of an on-key target" if target_ok[j] else "target off the key"
        rep.causes[cause] = rep.causes.get(cause, 0) + 1
        if len(rep.failed_notes) < keep_notes:
            r = onset_row[i]
            miss = np.linalg.norm(
                scene.tips[hand_of[i], r, n["finger"] - 1] - scene.targets[hand_of[i], r, n["finger"] - 1]
            )
            detail = {
                1: f"angle {scene.angles[r, pidx[n['pitch']]] / press:.0%} of the press",
                2: f"{out[j] * 1e3:.1f} mm outside",
                3: f"{dz[j] * 1e3:+.1f} mm from the pressed top",
            }[int(kind[j])]
            detail += f"; pad {miss * 1e3:.1f} mm from its IK target ({cause})"
            rep.failed_notes.append(
                (name, kb.pitch_name(int(n["pitch"])), n["hand"], n["finger"], n["start_s"], detail)
            )

    # mid-note
    kind, *_ = _on_key(scene, notes, hand_of, (fi, mid_row[fi]), pidx)
    holdable = np.array([not r for r in reasons])
    rep.mid_ok = int((kind == 0).sum())
    rep.mid_holdable_ok = int(((kind == 0) & holdable[fi]).sum())

    # the hold: every sample from the onset to the hold end
    which, rows = _spans(t, start[fi] - EPS, hold_end[fi] + EPS)
    which = fi[which]
    kind, out, dz, _ = _on_key(scene, notes, hand_of, (which, rows), pidx)
    counted = holdable[which]
    rep.hold_samples = int(counted.sum())
    rep.hold_samples_ok = int((counted & (kind == 0)).sum())
    bad = np.zeros(len(notes), bool)
    np.logical_or.at(bad, which, kind != 0)
    rep.hold_ok = int((holdable & fingered & ~bad).sum())
    order = np.lexsort((rows, which))
    first_bad = {}
    for j in order[kind[order] != 0]:
        first_bad.setdefault(int(which[j]), j)
    for i, j in first_bad.items():
        if not holdable[i]:
            continue
        name = KINDS[kind[j]]
        rep.hold_failures[name] = rep.hold_failures.get(name, 0) + 1
        if len(rep.failed_holds) < keep_notes:
            n = notes[i]
            rep.failed_holds.append(
                (
                    name,
                    kb.pitch_name(int(n["pitch"])),
                    n["hand"],
                    n["finger"],
                    n["start_s"],
                    round(float(t[rows[j]]), 4),
                    f"outside {out[j] * 1e3:.1f} mm, height {dz[j] * 1e3:+.1f} mm, "
                    f"angle {scene.angles[rows[j], pidx[n['pitch']]] / press:.0%}",
                )
            )


def _mid_times(start, end):
    """The mid-note instant: half the note, or its hold end if earlier, never before the onset."""
    return np.maximum(np.minimum((start + end) / 2, end - RELEASE_ALLOWANCE), start)


def _key_f1(rep, scene, notes, pidx):
    from ..assets import keyboard as kb

    g = np.flatnonzero(scene.grid)
    tg = scene.t[g]
    pressed = scene.angles[g] > PRESSED_SHARE * kb.KEY_PRESS_ANGLE
    K = pressed.shape[1]
    start = np.array([float(n["start_s"]) for n in notes])
    end = np.array([float(n["end_s"]) for n in notes])
    key = np.array([pidx[int(n["pitch"])] for n in notes], int)
    planned = np.array([_planned_end(n) for n in notes])

    def missed(due_end, tol):
        which, rows = _spans(tg, start + tol, due_end - tol, right=False)
        return int((_mark((len(g), K), key[which], rows) & ~pressed).sum())

    for k, tol in enumerate((0.0, TOL_F1)):
        which, rows = _spans(tg, start - tol, end + tol, right=False)
        may = _mark((len(g), K), key[which], rows)
        rep.key_tp[k] = int((pressed & may).sum())
        rep.key_fp[k] = int((pressed & ~may).sum())
        rep.key_fn[k] = missed(end, tol)
    rep.key_fn_plan = [missed(planned, 0.0), missed(planned, TOL_F1)]


def _keys_without_note(rep, scene, notes, pidx):
    from ..assets import keyboard as kb

    start = np.array([float(n["start_s"]) for n in notes])
    end = np.array([max(float(n["end_s"]), float(n["start_s"]) + MIN_NOTE) for n in notes])
    key = np.array([pidx[int(n["pitch"])] for n in notes], int)
    which, rows = _spans(scene.t, start - STRIKE_LEAD, end + RELEASE_LAG)
    allowed = _mark(scene.angles.shape, key[which], rows)
    bad = (scene.angles > KEY_DOWN_SHARE * kb.KEY_PRESS_ANGLE) & ~allowed
    rep.keys_without_note = int(bad.sum())
    rep.keys_without_note_pitches = [kb.pitch_name(int(scene.pitches[j])) for j in np.flatnonzero(bad.any(0))]
    return start, end, key


def _pads(rep, scene, notes, pidx, windows):
    """Sinks, and which keys have a pad on them (S, K) for the keys moving alone."""
    from ..assets import keyboard as kb

    S, K = scene.angles.shape
    touched = np.zeros((S, K), bool)
    which, rows = windows
    play = {}  # (hand, finger) -> (note key, row) pairs: the key it plays, in its note's window
    key_of = np.array([pidx[int(n["pitch"])] for n in notes], int)
    for j, (h, f) in enumerate((n["hand"], int(n["finger"])) for n in notes):
        play.setdefault((h, f), []).append(j)
    for si, s in enumerate(scene.sides):
        for f in range(5):
            cand, key, out, height = scene.near_keys(si, f)
            on = (out <= TOL_XY) & (height <= TOL_Z)
            touched[np.repeat(np.arange(S), 4)[on.ravel()], cand[on]] = True
            sink = (out <= 0.0) & (-height > TOL_SINK)
            if not sink.any():
                continue
            own_key = np.full((S, K), False)
            mine = np.isin(which, play.get((s, f + 1), ()))
            own_key[rows[mine], key_of[which[mine]]] = True
            own = own_key[np.arange(S)[:, None], cand]
            hit = np.flatnonzero(sink.any(1))
            rep.sink_samples += len(hit)
            _, t_out, t_height = _against_top(scene.targets[si, :, f][:, None, :], *key)
            t_sink = sink & (t_out <= 0.0) & (-t_height > TOL_SINK)
            rep.sink_target_too += int(t_sink.any(1).sum())
            rep.sink_other_key += int((sink & ~own).any(1).sum())
            depth = np.where(sink, -height, 0).max(1)
            rep.max_sink_mm = max(rep.max_sink_mm, float(depth.max()) * 1e3)
            for r in hit[:3]:
                c = cand[r][np.argmax(np.where(sink[r], -height[r], -1))]
                rep.sinks.append(
                    (
                        round(float(scene.t[r]), 3),
                        s,
                        f + 1,
                        kb.pitch_name(int(scene.pitches[c])),
                        round(float(depth[r]) * 1e3, 1),
                        "own key" if own[r][list(cand[r]).index(c)] else "other key",
                    )
                )
    return touched


def _keys_moving_alone(rep, scene, touched):
    from ..assets import keyboard as kb

    g = np.flatnonzero(scene.grid)
    a = scene.angles[g]
    moved = np.abs(np.diff(a, axis=0)) > MOVE_SHARE * kb.KEY_PRESS_ANGLE
    alone = moved & ~touched[g[:-1]] & ~touched[g[1:]]
    rep.keys_moving_alone = int(alone.sum())
    rep.keys_moving_alone_pitches = [kb.pitch_name(int(scene.pitches[j])) for j in np.flatnonzero(alone.any(0))]
    r, k = np.nonzero(alone)
    rep.keys_moving_alone_at = [
        (round(float(scene.t[g[i]]), 3), kb.pitch_name(int(scene.pitches[j]))) for i, j in zip(r[:6], k[:6])
    ]


def _anticipation(rep, scene, notes, pidx):
    from ..assets import keyboard as kb

    t = scene.t
    start = np.array([float(n["start_s"]) for n in notes])
    ok = np.array([n["hand"] in scene.sides and int(n["finger"]) in range(1, 6) for n in notes], bool)
    idx = np.flatnonzero(ok)
    if not len(idx):
        return
    # the finger's previous onset bounds the search
    prev = np.full(len(notes), -np.inf)
    last = {}
    for i in idx[np.argsort(start[idx], kind="stable")]:
        k = (notes[i]["hand"], int(notes[i]["finger"]))
        if k in last and start[last[k]] < start[i]:
            prev[i] = start[last[k]]
        last[k] = i
    lo = np.maximum(start - LEAD_MAX, prev)
    which, rows = _spans(t, lo[idx], start[idx] + EPS)
    which = idx[which]
    keys = np.array([pidx[int(n["pitch"])] for n in notes], int)
    hand_of = np.array([scene.sides.index(n["hand"]) if ok[i] else 0 for i, n in enumerate(notes)], int)
    fingers = np.array([int(n["finger"]) for n in notes], int)
    over = np.zeros(len(rows), bool)
    for si in range(len(scene.sides)):
        for f in range(1, 6):
            sel = np.flatnonzero((hand_of[which] == si) & (fingers[which] == f))
            if len(sel):
                _, o, h = scene.against(si, f, rows[sel], keys[which[sel]])
                over[sel] = (o <= TOL_XY) & (h >= -TOL_SINK)
    rest = scene.angles[rows, keys[which]] <= REST_SHARE * kb.KEY_PRESS_ANGLE
    leads = np.zeros(len(notes))
    # rows of each note are consecutive and increasing: walk them back from the onset
    bounds = np.searchsorted(which, idx, "left"), np.searchsorted(which, idx, "right")
    for i, a, b in zip(idx, *bounds):
        if b <= a:
            continue
        r_rest = np.flatnonzero(rest[a:b])
        strike = a + (r_rest[-1] if len(r_rest) else b - 1 - a)
        if not over[strike]:
            continue
        gaps = np.flatnonzero(~over[a : strike + 1])
        first = a + (gaps[-1] + 1 if len(gaps) else 0)
        leads[i] = t[rows[strike]] - t[rows[first]]
    rep.leads_ms = [round(float(x) * 1e3, 1) for x in leads[idx]]


def _smoothness(rep, scene, motion):
    g = np.flatnonzero(scene.grid)
    if len(g) < 4:
        return
    dt = float(np.median(np.diff(scene.t[g])))
    whole = g[scene.frames[g] == np.round(scene.frames[g])]
    for si, s in enumerate(scene.sides):
        pads = scene.tips[si, g]  # (G, 5, 3)
        jt = np.diff(pads, 3, axis=0) / dt**3
        rep.jerk_tip_sq += float((jt**2).sum())
        rep.jerk_tip_n += jt.shape[0] * jt.shape[1]
        wrist = scene.sampler.wrist(s)
        jw = np.diff(wrist[g, :3, 3], 3, axis=0) / dt**3
        rep.jerk_wrist_sq += float((jw**2).sum())
        rep.jerk_wrist_n += jw.shape[0]
        if len(whole) > 1:
            w = wrist[whole]
            step = np.diff(scene.t[whole])
            local = np.einsum("sji,sfj->sfi", w[:, :3, :3], scene.tips[si, whole] - w[:, None, :3, 3])
            speed = np.linalg.norm(np.diff(local, axis=0), axis=2) / step[:, None]
            rep.fast_frames += int((speed > FAST_FINGER_SPEED).any(1).sum())
            turn = _turn_deg(w[:-1, :3, :3], w[1:, :3, :3]) / step
            rep.fast_turns += int((turn > FAST_TURN_SPEED).sum())
    if motion is not None:
        for hand in motion.hands.values():
            for c in hand.fingertip_targets.values():
                j = np.searchsorted(c.times, c.times + JUMP_TIME, "right") - 1
                rep.target_jumps += int((np.linalg.norm(c.values[j] - c.values, axis=1) > JUMP_DISTANCE).sum())


def _limits(rep, scene):
    for s in scene.sides:
        chain = scene.sampler.chain[s]
        r = scene.rots[s]  # (S, J, 3, 3)
        eu = euler_xyz_deg(r)
        st = swing_twist_deg(r)
        for j, (_f, joint, bone, *_rest) in enumerate(chain):
            lim = np.array([joint.limits.get(a, (0.0, 0.0)) for a in "xyz"])  # (3, 2)
            ex_e = np.maximum(lim[:, 0] - eu[:, j], eu[:, j] - lim[:, 1]).max(1)
            ex_s = np.maximum(lim[:, 0] - st[:, j], st[:, j] - lim[:, 1]).max(1)
            ex = np.minimum(ex_e, ex_s) if "y" in joint.limits else ex_e
            over = ex > TOL_DEG
            rep.limit_samples += int(over.sum())
            if ex.max() > rep.max_limit_excess_deg:
                k = int(np.argmax(ex))
                rep.max_limit_excess_deg = float(ex.max())
                rep.limit_worst = (
                    f"{bone} at {scene.t[k]:.3f} s: euler {np.round(eu[k, j], 1).tolist()} "
                    f"swing/twist {np.round(st[k, j], 1).tolist()} limits {joint.limits}"
                )


def _spacing(rep, scene):
    tips, t = scene.tips, scene.t
    for si, s in enumerate(scene.sides):
        for a in range(5):
            for b in range(a + 1, 5):
                d = np.linalg.norm(tips[si, :, a] - tips[si, :, b], axis=1)
                k = int(np.argmin(d))
                if d[k] * 1e3 < rep.min_tip_distance_mm:
                    rep.min_tip_distance_mm = float(d[k]) * 1e3
                    rep.min_tip_pair = f"{s} {a + 1}-{b + 1} at {t[k]:.3f} s"
    if len(scene.sides) == 2:
        d = np.linalg.norm(tips[0][:, :, None, :] - tips[1][:, None, :, :], axis=3).min((1, 2))
        rep.min_between_hands_mm = float(d.min()) * 1e3


def _palms(rep, scene):
    """Above the white keys' tops (keyboard depth) or a black key's (its outline)."""
    from ..assets import keyboard as kb

    black = kb.is_black(scene.pitches)
    brects, btop = scene.rects[black, 0], scene.top[black].max()
    S = len(scene.t)
    for s in scene.sides:
        for lo in range(0, S, PALM_CHUNK):
            palm = scene.sampler.palm_points(s, np.arange(lo, min(lo + PALM_CHUNK, S)))
            if palm is None:
                break
            x, y = palm[..., 0:1], palm[..., 1:2]
            on_black = ((x >= brects[:, 0]) & (x <= brects[:, 1]) & (y >= brects[:, 2]) & (y <= brects[:, 3])).any(-1)
            top_z = np.where(
                on_black, btop, np.where((y[..., 0] >= 0) & (y[..., 0] <= kb.WHITE_KEY_LENGTH), 0.0, -np.inf)
            )
            clearance = (palm[..., 2] - top_z).min(-1)
            k = int(clearance.argmin())
            if clearance[k] * 1e3 < rep.min_palm_clearance_mm:
                rep.min_palm_clearance_mm = float(clearance[k]) * 1e3
                rep.min_palm_at = f"{s} at {scene.t[lo + k]:.3f} s"


def sample_times(record, grid_step=1, subframes=4):
    """(frames to sample, sorted; which of them are the grid): ``subframes`` a frame every
    ``grid_step`` frames over the record's frame range, every onset and mid-note instant."""
    fps, f0 = float(record["fps"]), record["start_frame"]
    step = grid_step / subframes
    grid = record["frame_start"] + np.arange(int((record["frame_end"] - record["frame_start"]) / step) + 1) * step
    notes = record["notes"]
    start = np.array([float(n["start_s"]) for n in notes])
    end = np.array([float(n["end_s"]) for n in notes])
    extra = f0 + np.concatenate([start, _mid_times(start, end)]) * fps
    frames = np.unique(np.round(np.concatenate([grid, extra]), 6))
    return frames, np.isin(frames, np.round(grid, 6))


def evaluate_loaded(result, record, grid_step=1, subframes=4, keep_notes=20, motion=None) -> "FileReport":
    """Check a performance just animated (``result``: performance.LoadResult, ``record``:
    the ``piano_performance.json`` dict) in the current scene. ``motion`` (default: the
    result's) is the motion.model.PerformanceMotion the target jumps are counted on."""
    import bpy

    t0 = time.perf_counter()
    objs = result.objects
    scene = bpy.context.scene
    fps = float(record["fps"])
    notes = record["notes"]
    pitches, rects, top = _key_tables()
    pidx = {int(p): i for i, p in enumerate(pitches)}
    rep = FileReport(result.filepath, notes=len(notes))

    frames, grid = sample_times(record, grid_step, subframes)
    sampler = _Sampler(objs, bpy.context.evaluated_depsgraph_get(), pitches, len(frames))
    _hide_meshes(objs, True)
    try:
        for k, f in enumerate(frames):
            fi = int(np.floor(f))
            scene.frame_set(fi, subframe=float(f - fi))
            sampler.read(bpy.context.evaluated_depsgraph_get(), k)
    finally:
        _hide_meshes(objs, False)
    t_s = (frames - record["start_frame"]) / fps
    sc = _Scene(sampler, frames, t_s, grid, pitches, rects, top)
    rep.samples, rep.grid_samples = len(frames), int(grid.sum())
    t1 = time.perf_counter()
    rep.seconds["sampling"] = t1 - t0

    if notes:
        _check_notes(rep, sc, notes, pidx, keep_notes)
        _key_f1(rep, sc, notes, pidx)
        start, end, _ = _keys_without_note(rep, sc, notes, pidx)
        windows = _spans(t_s, start - STRIKE_LEAD, end + RELEASE_LAG)
        touched = _pads(rep, sc, notes, pidx, windows)
        _keys_moving_alone(rep, sc, touched)
        _anticipation(rep, sc, notes, pidx)
    if motion is None and getattr(result, "pipeline", None) is not None:
        motion = result.pipeline.motion
    _smoothness(rep, sc, motion)
    _limits(rep, sc)
    _spacing(rep, sc)
    _palms(rep, sc)
    rep.seconds["checks"] = time.perf_counter() - t1
    return rep


def animate_file(path, hand_size="M", fps=30, optimise_poses=True):
    """Animate ``path`` in an empty scene: (load result, its piano_performance.json record)."""
    import bpy

    from . import performance

    bpy.ops.wm.read_homefile(use_empty=True)
    result = performance.load(
        bpy.context, str(path), hand_size=hand_size, frame_rate=fps, optimise_poses=optimise_poses, verbose=False
    )
    return result, json.loads(bpy.data.texts[performance.TEXT_JSON].as_string())


def evaluate_blend(path, grid_step=1, subframes=4) -> FileReport:
    """Open the saved scene ``path`` (made by ``performance.load``) and check it; without the
    pipeline's motion at hand its target jumps are not counted."""
    import bpy

    from . import performance
    from .scene import scene_objects

    t0 = time.perf_counter()
    bpy.ops.wm.open_mainfile(filepath=str(path))
    record = json.loads(bpy.data.texts[performance.TEXT_JSON].as_string())
    saved = SimpleNamespace(filepath=str(path), objects=scene_objects(), pipeline=None)
    rep = evaluate_loaded(saved, record, grid_step=grid_step, subframes=subframes)
    rep.seconds = {"open": time.perf_counter() - t0 - sum(rep.seconds.values()), **rep.seconds}
    return rep


def evaluate_file(path, hand_size="M", fps=30, grid_step=1, optimise_poses=True, subframes=4) -> FileReport:
    """Animate ``path`` in an empty scene and check it."""
    t0 = time.perf_counter()
    result, record = animate_file(path, hand_size, fps, optimise_poses)
    load_s = time.perf_counter() - t0
    rep = evaluate_loaded(result, record, grid_step=grid_step, subframes=subframes)
    rep.released_early = int(result.pipeline.motion.report["notes_released_early"])
    rep.seconds = {"animate": load_s, **rep.seconds}
    return rep
