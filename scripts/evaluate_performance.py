"""Is the performance played correctly? Checked in the evaluated Blender scene (after IK).

    .venv/bin/python scripts/evaluate_performance.py FILE.mid [FILE.mid ...]
    .venv/bin/python scripts/evaluate_performance.py --all          # every shared MIDI file
    options: --hand-size M  --fps 30  --no-optimise  --json OUT.json  --grid-step 1  --details

Each file is animated with ``piano_anim.blender.performance.load`` (the whole pipeline,
as the add-on runs it) in an empty scene; then the scene is evaluated with
``scene.frame_set(frame, subframe=...)`` at every note onset (exact sub-frame) and on a
grid of whole frames (every ``--grid-step`` frames over the performance), and read back
from the evaluated depsgraph: fingertip pads (tail of each ``.03`` bone,
``matrix_world @ pose_bone.tail``), the chain bones' evaluated pose matrices, and every
key's evaluated rotation. The hand meshes are hidden while sampling (they do not move
the bones; Blender skinning them would only cost time: the palms are skinned here).

Checks (tolerances below, in the key's own frame: a fingertip is taken into the frame the
key has at rest, by the key's evaluated rotation about its hinge):
  onset   at the onset of every note the key is down (evaluated angle within 2 % of
          ``press_angle``) and the pad of the planned finger is on the key's top face:
          at most TOL_XY outside the top face's outline (across or along the key) and
          within TOL_Z of the pressed surface's height. Failure kinds: ``no finger``
          (the fingering left the note out), ``key not down``, ``off key`` (outside the
          top face), ``height`` (above or below the pressed surface).
  keys    no key is down (angle > 10 % of the press) outside a note of its pitch (from
          STRIKE_LEAD before the onset to RELEASE_LAG after the note's end).
  sink    no pad is more than TOL_SINK below the (moving) top face of any key, inside
          that key's outline (own key or another).
  limits  every chain joint inside its limits (assets.hand_geometry) within TOL_DEG, read
          as the evaluated local rotation relative to rest (of a split MCP: both its
          bones, see blender/hand_rig.py) as XYZ Euler angles, the parametrisation of
          the Limit Rotation constraints and of one-axis bones' IK limits. The thumb's
          CMC, one bone free about three axes, passes if inside them either so (FK) or
          as swing (x, z) + twist (y), which Blender's IK limits apply to there. Locked
          axes count as (0, 0).
  spacing the smallest distance between two pads of one hand, and between the hands.
  palms   the lowest point of each palm (the hand mesh's vertices carried mostly by the
          wrist and metacarpal bones, skinned from the sampled bone matrices as the
          Armature modifier does; the subdivided surface lies above its cage's lowest
          vertex) above the top of the keys at rest under it: reported, not a failure.

Prints one row per file, totals per collection and overall. Importable: ``evaluate_file``
returns a ``FileReport`` (tests/test_played_correctly.py uses it).
"""

import argparse
import glob
import json
import os
import sys
import time
from dataclasses import asdict, dataclass, field

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "data"))

TOL_XY = 0.002  # m, pad outside the key's top face (across / along)
TOL_Z = 0.002  # m, pad above / below the pressed top surface at the onset
TOL_SINK = 0.002  # m, pad below the top face of a key, inside its outline
TOL_DEG = 1.0  # degrees beyond a joint limit
DOWN_SHARE = 0.98  # key angle at the onset, share of press_angle
KEY_DOWN_SHARE = 0.10  # a key counts as down above this share of press_angle
STRIKE_LEAD = 0.060  # s: a key may start down this long before its note's onset
RELEASE_LAG = 0.080  # s: and be back up this long after the note's end
MIN_NOTE = 0.020  # s: a zero-length note still holds its key this long


@dataclass
class FileReport:
    path: str
    notes: int = 0
    correct: int = 0
    failures: dict = field(default_factory=dict)  # kind -> count
    causes: dict = field(default_factory=dict)  # "IK short of an on-key target" / "target off the key" -> count
    failed_notes: list = field(default_factory=list)  # (kind, pitch, hand, finger, start_s, detail)
    max_offkey_mm: float = 0.0  # worst pad distance outside the top face at an onset
    max_height_mm: float = 0.0  # worst |pad z - pressed top| at an onset
    keys_without_note: int = 0  # (frame, key) samples
    keys_without_note_pitches: list = field(default_factory=list)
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
    samples: int = 0
    released_early: int = 0  # keys that start rising before their note's end (the motion's own count)
    seconds: dict = field(default_factory=dict)

    @property
    def share(self) -> float:
        return self.correct / self.notes if self.notes else 1.0


# --- geometry of the keys (keyboard frame, key at rest) --------------------------------
def _key_tables():
    from piano_anim.assets import keyboard as kb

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


# --- sampling the evaluated scene -----------------------------------------------------
class _Sampler:
    """Reads pads, chain-bone matrices and key angles of ``samples`` evaluated scenes (the
    keys' hinges once: a key turns about its origin, which does not move). ``read`` stores
    one sample's raw arrays; ``hand`` turns them into world points and joint rotations."""

    def __init__(self, objs, dg, pitches, samples):
        from piano_anim.blender.hand_rig import joint_parent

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
        # bone indices: tips (fingers 1-5), IK targets and chain bones with their parents
        self.tip_idx, self.target_idx, self.chain = {}, {}, {}
        self.world, self.mats, self.tails, self.palm = {}, {}, {}, {}
        for s, rig in self.rigs.items():
            names = [b.name for b in rig.armature.pose.bones]
            self.tip_idx[s] = [names.index(rig.tip_bone(f)) for f in range(1, 6)]
            self.target_idx[s] = [names.index(rig.ik_target(f)) for f in range(1, 6)]
            chain = []
            for f in range(1, 6):
                spec = rig.geometry.finger(f)
                for joint, bone in zip(spec.joints, rig.chain(f)):
                    pb = rig.armature.pose.bones[bone]
                    above = joint_parent(pb)
                    rest = np.array(pb.bone.matrix_local)[:3, :3]
                    prest = np.array(above.bone.matrix_local)[:3, :3]
                    chain.append((f, joint, bone, names.index(bone), names.index(above.name), prest.T @ rest))
            self.chain[s] = chain
            n = len(names)
            self.palm[s] = _palm_skin(objs.meshes.get(s), rig.armature, names)
            self.world[s] = np.zeros((samples, 4, 4))  # the armature's matrix_world
            self.mats[s] = np.zeros((samples, n * 16), np.float32)  # pose matrices, column-major
            self.tails[s] = np.zeros((samples, n * 3), np.float32)

    def read(self, dg, k):
        """Sample ``k`` from the evaluated depsgraph ``dg``."""
        for s, rig in self.rigs.items():
            ev = rig.armature.evaluated_get(dg)
            self.world[s][k] = np.array(ev.matrix_world)
            ev.pose.bones.foreach_get("matrix", self.mats[s][k])
            ev.pose.bones.foreach_get("tail", self.tails[s][k])
        self.objects.foreach_get("matrix_world", self._key_buf)
        m = self._key_buf.reshape(-1, 4, 4)[self.key_rows].astype(float)  # column-major: m[i, col, row]
        self.angles[k] = np.arctan2(m[:, 1, 2], m[:, 1, 1])

    def palm_points(self, s):
        """Of every sample, hand ``s``'s palm vertices in the world (S, V, 3) (None
        without a mesh): linear blend skinning with the sampled pose matrices."""
        if self.palm[s] is None:
            return None
        bones, weights, local = self.palm[s]
        w = self.world[s]
        mats = self.mats[s].reshape(len(w), -1, 4, 4).transpose(0, 1, 3, 2)[:, bones].astype(float)
        skin = np.einsum("vb,sbij,bvj->svi", weights, mats, local, optimize=True)
        return np.einsum("sij,svj->svi", w[:, :3, :3], skin[..., :3]) + w[:, None, :3, 3]

    def hand(self, s):
        """Of every sample, hand ``s``: pads (S, 5, 3) and IK targets (S, 5, 3) in the world
        (tails of the tip bones, heads = pose-matrix translations of the targets) and the
        chain joints' local rotations relative to rest (S, J, 3, 3)."""
        w = self.world[s]
        samples = len(w)
        mats = self.mats[s].reshape(samples, -1, 4, 4).transpose(0, 1, 3, 2)
        tails = self.tails[s].reshape(samples, -1, 3)
        wr, wt = w[:, :3, :3].transpose(0, 2, 1), w[:, None, :3, 3]
        tips = tails[:, self.tip_idx[s]].astype(float) @ wr + wt
        targets = mats[:, self.target_idx[s]][..., :3, 3].astype(float) @ wr + wt
        r = mats[:, :, :3, :3].astype(float)
        chain = self.chain[s]
        bi = [c[3] for c in chain]
        pi = [c[4] for c in chain]
        rel_t = np.array([c[5] for c in chain]).transpose(0, 2, 1)
        rots = rel_t @ r[:, pi].transpose(0, 1, 3, 2) @ r[:, bi]
        return tips, targets, rots


def _palm_skin(mesh, armature, bone_names):
    """(bone indices (B,), weights (V, B), the rest points in each bone's rest frame
    (B, V, 4)) of the vertices of ``mesh`` carried mostly (over half) by bones that are
    not a finger's nor the arm's, or None: a sample's pose matrices (armature space)
    then skin them."""
    if mesh is None:
        return None
    from piano_anim.assets.hand_geometry import RIG_NAMES
    from piano_anim.blender.hand_rig import ARM_BONES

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


def evaluate_loaded(result, record, grid_step=1, keep_notes=20) -> FileReport:
    """Check a performance just animated (``result``: performance.LoadResult, ``record``:
    the ``piano_performance.json`` dict) in the current scene."""
    import bpy

    from piano_anim.assets import keyboard as kb

    t0 = time.perf_counter()
    objs = result.objects
    scene = bpy.context.scene
    fps = float(record["fps"])
    start_frame = record["start_frame"]
    notes = record["notes"]
    pitches, rects, top = _key_tables()
    pidx = {int(p): i for i, p in enumerate(pitches)}
    press = kb.KEY_PRESS_ANGLE
    rep = FileReport(result.filepath, notes=len(notes))

    onset_frames = np.array([n["start_frame"] for n in notes], float)
    grid = np.arange(record["frame_start"], record["frame_end"] + 1, grid_step, dtype=float)
    frames = np.unique(np.concatenate([onset_frames, grid]))
    S = len(frames)
    sampler = _Sampler(objs, bpy.context.evaluated_depsgraph_get(), pitches, S)
    sides = sampler.sides
    hinges = sampler.hinges
    _hide_meshes(objs, True)
    try:
        for k, f in enumerate(frames):
            fi = int(np.floor(f))
            scene.frame_set(fi, subframe=float(f - fi))
            sampler.read(bpy.context.evaluated_depsgraph_get(), k)
    finally:
        _hide_meshes(objs, False)
    angles = sampler.angles
    tips = np.zeros((len(sides), S, 5, 3))
    targets = np.zeros((len(sides), S, 5, 3))  # IK targets (where motion put the pads)
    rots = {}
    for si, s in enumerate(sides):
        tips[si], targets[si], rots[s] = sampler.hand(s)
    rep.samples = S
    t1 = time.perf_counter()
    rep.seconds["sampling"] = t1 - t0

    # --- onsets
    row = np.searchsorted(frames, onset_frames)
    kinds = {}
    for n, r in zip(notes, row):
        hand, finger, p = n["hand"], int(n["finger"]), int(n["pitch"])
        ki = pidx[p]
        kind, detail = None, ""
        if finger not in range(1, 6) or hand not in sides:
            kind = "no finger"
        else:
            a = angles[r, ki]
            si = sides.index(hand)
            pad, target = tips[si, r, finger - 1], targets[si, r, finger - 1]
            q, off, dz = _against_top(pad, a, hinges[ki], rects[ki], top[ki])
            _, t_off, t_dz = _against_top(target, a, hinges[ki], rects[ki], top[ki])
            target_ok = t_off <= TOL_XY and abs(t_dz) <= TOL_Z
            miss = float(np.linalg.norm(pad - target)) * 1e3
            off, dz = float(off), float(dz)
            rep.max_offkey_mm = max(rep.max_offkey_mm, off * 1e3)
            rep.max_height_mm = max(rep.max_height_mm, abs(dz) * 1e3)
            if a < DOWN_SHARE * press:
                kind, detail = "key not down", f"angle {a / press:.0%} of the press"
            elif off > TOL_XY:
                kind, detail = (
                    "off key",
                    f"{off * 1e3:.1f} mm outside (x {q[0] - kb.key_centre_x(p):+.4f}, y {q[1]:.4f})",
                )
            elif abs(dz) > TOL_Z:
                kind, detail = "height", f"{dz * 1e3:+.1f} mm from the pressed top"
        if kind is None:
            rep.correct += 1
        else:
            if kind != "no finger":
                cause = "IK short of an on-key target" if target_ok else "target off the key"
                rep.causes[cause] = rep.causes.get(cause, 0) + 1
                detail += f"; pad {miss:.1f} mm from its IK target ({cause})"
            kinds[kind] = kinds.get(kind, 0) + 1
            if len(rep.failed_notes) < keep_notes:
                rep.failed_notes.append((kind, kb.pitch_name(p), hand, finger, n["start_s"], detail))
    rep.failures = kinds

    # --- keys down without a note
    t_s = (frames - start_frame) / fps
    # each note's window: samples a..b (rows of t_s) from STRIKE_LEAD before its onset to
    # RELEASE_LAG after its end
    windows = np.searchsorted(
        t_s,
        np.reshape(
            [(n["start_s"] - STRIKE_LEAD, max(n["end_s"], n["start_s"] + MIN_NOTE) + RELEASE_LAG) for n in notes],
            (-1, 2),
        ),
    )
    allowed = np.zeros((S, len(pitches)), bool)
    for n, (a, b) in zip(notes, windows):
        allowed[a : b + 1, pidx[int(n["pitch"])]] = True
    bad = (angles > KEY_DOWN_SHARE * press) & ~allowed
    rep.keys_without_note = int(bad.sum())
    rep.keys_without_note_pitches = sorted({kb.pitch_name(int(pitches[j])) for j in np.flatnonzero(bad.any(0))})

    # --- sinking: each pad against the keys around it
    play = {}  # (hand, finger) -> list of (a, b, key index): the key it plays, in its note's window
    for n, (a, b) in zip(notes, windows):
        play.setdefault((n["hand"], int(n["finger"])), []).append((a, b, pidx[int(n["pitch"])]))
    centres = kb.key_centre_x(pitches)
    order = np.argsort(centres)
    for si, s in enumerate(sides):
        for f in range(5):
            pad = tips[si, :, f]  # (S, 3)
            j = np.searchsorted(centres[order], pad[:, 0])
            cand = np.stack([order[np.clip(j + d, 0, len(order) - 1)] for d in (-2, -1, 0, 1)], 1)  # (S, 4)
            key = (angles[np.arange(S)[:, None], cand], hinges[cand], rects[cand], top[cand])
            _, out, height = _against_top(pad[:, None, :], *key)
            depth = -height
            sink = (out <= 0.0) & (depth > TOL_SINK)
            if not sink.any():
                continue
            own = np.zeros_like(sink)
            for a, b, ki in play.get((s, f + 1), ()):
                own[a : b + 1] |= cand[a : b + 1] == ki
            rows = np.flatnonzero(sink.any(1))
            rep.sink_samples += len(rows)
            # the IK target there too (motion put it into the key) or only the pad (IK short)
            _, t_out, t_height = _against_top(targets[si, :, f][:, None, :], *key)
            t_sink = sink & (t_out <= 0.0) & (-t_height > TOL_SINK)
            rep.sink_target_too += int(t_sink.any(1).sum())
            rep.sink_other_key += int((sink & ~own).any(1).sum())
            d = np.where(sink, depth, 0).max(1)
            rep.max_sink_mm = max(rep.max_sink_mm, float(d.max()) * 1e3)
            for r in rows[:3]:
                c = cand[r][np.argmax(np.where(sink[r], depth[r], -1))]
                rep.sinks.append(
                    (round(float(t_s[r]), 3), s, f + 1, kb.pitch_name(int(pitches[c])), round(float(d[r]) * 1e3, 1))
                )

    # --- joint limits
    for s in sides:
        chain = sampler.chain[s]
        r = rots[s]  # (S, J, 3, 3)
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
                    f"{bone} at {t_s[k]:.3f} s: euler {np.round(eu[k, j], 1).tolist()} "
                    f"swing/twist {np.round(st[k, j], 1).tolist()} limits {joint.limits}"
                )

    # --- spacing
    for si, s in enumerate(sides):
        for a in range(5):
            for b in range(a + 1, 5):
                d = np.linalg.norm(tips[si, :, a] - tips[si, :, b], axis=1)
                k = int(np.argmin(d))
                if d[k] * 1e3 < rep.min_tip_distance_mm:
                    rep.min_tip_distance_mm = float(d[k]) * 1e3
                    rep.min_tip_pair = f"{s} {a + 1}-{b + 1} at {t_s[k]:.3f} s"
    if len(sides) == 2:
        d = np.linalg.norm(tips[0][:, :, None, :] - tips[1][:, None, :, :], axis=3).min((1, 2))
        rep.min_between_hands_mm = float(d.min()) * 1e3

    # --- palms: above the white keys' tops (keyboard depth) or a black key's (its outline)
    black = kb.is_black(pitches)
    brects, btop = rects[black, 0], top[black].max()
    for s in sides:
        palm = sampler.palm_points(s)
        if palm is None:
            continue
        x, y = palm[..., 0:1], palm[..., 1:2]
        on_black = ((x >= brects[:, 0]) & (x <= brects[:, 1]) & (y >= brects[:, 2]) & (y <= brects[:, 3])).any(-1)
        top_z = np.where(on_black, btop, np.where((y[..., 0] >= 0) & (y[..., 0] <= kb.WHITE_KEY_LENGTH), 0.0, -np.inf))
        rep.min_palm_clearance_mm = min(rep.min_palm_clearance_mm, float((palm[..., 2] - top_z).min()) * 1e3)
    rep.seconds["checks"] = time.perf_counter() - t1
    return rep


def character_tips(char, frames):
    """The character's pads (tails of its tip bones, ``blender.bone_map``) at ``frames``,
    in the keyboard frame: {side: (frames, 5, 3)}, and the keys' angles (frames, 88) and
    hinges (88, 3) there."""
    import bpy

    from piano_anim.assets.hand_geometry import RIG_NAMES

    pitches = np.arange(21, 109)
    g_inv = np.linalg.inv(char.placement) if char.place == "piano" else np.eye(4)
    arm, scene = char.armature, bpy.context.scene
    names = [b.name for b in arm.pose.bones]
    tips = {s: [names.index(char.bone_map.tip(f, s)) for f in RIG_NAMES] for s in ("R", "L")}
    keys = [char.load.objects.piano.keys[int(p)] for p in pitches]
    out = {s: np.zeros((len(frames), 5, 3)) for s in tips}
    angles = np.zeros((len(frames), len(keys)))
    hinges = None
    buf = np.empty(len(names) * 3, np.float32)
    for k, f in enumerate(frames):
        fi = int(np.floor(f))
        scene.frame_set(fi, subframe=float(f - fi))
        dg = bpy.context.evaluated_depsgraph_get()
        ev = arm.evaluated_get(dg)
        to_kb = g_inv @ np.array(ev.matrix_world)
        ev.pose.bones.foreach_get("tail", buf)
        t = buf.reshape(-1, 3).astype(float)
        for s, idx in tips.items():
            out[s][k] = t[idx] @ to_kb[:3, :3].T + to_kb[:3, 3]
        m = np.array([g_inv @ np.array(key.evaluated_get(dg).matrix_world) for key in keys])
        angles[k] = np.arctan2(m[:, 2, 1], m[:, 1, 1])
        hinges = m[:, :3, 3]
    return out, angles, hinges


def evaluate_character(char, record) -> FileReport:
    """The onset check of ``evaluate_loaded`` on the character's own pads
    (``blender.character.CharacterResult``): the planned finger on its key's top face, the
    key down (``correct``, ``failures``). The same at each note's middle where its key is
    still down goes to ``causes`` ("... (hold)"), not counted: our own motion lifts some
    fingers and keys before a note's end (the motion's ``notes_released_early``)."""
    from piano_anim.assets import keyboard as kb

    t0 = time.perf_counter()
    pitches, rects, top = _key_tables()
    notes = record["notes"]
    onsets = [n["start_frame"] for n in notes]
    middles = [(n["start_frame"] + n["end_frame"]) / 2 for n in notes]
    tips, angles, hinges = character_tips(char, onsets + middles)
    rep = FileReport(char.load.filepath, notes=len(notes))
    for k, n in enumerate(notes):
        hand, finger, p = n["hand"], int(n["finger"]), int(n["pitch"])
        ki = p - int(pitches[0])
        kinds = []
        for row, phase in ((k, ""), (k + len(notes), " (hold)")):
            if finger not in range(1, 6):
                kinds.append("no finger")
                break
            _, off, dz = _against_top(tips[hand][row, finger - 1], angles[row, ki], hinges[ki], rects[ki], top[ki])
            off, dz = float(off), float(dz)
            if not phase:
                rep.max_offkey_mm = max(rep.max_offkey_mm, off * 1e3)
                rep.max_height_mm = max(rep.max_height_mm, abs(dz) * 1e3)
            if angles[row, ki] < DOWN_SHARE * kb.KEY_PRESS_ANGLE:
                if not phase:
                    kinds.append("key not down")
            elif off > TOL_XY:
                kinds.append("off key" + phase)
            elif abs(dz) > TOL_Z:
                kinds.append("height" + phase)
            if kinds and len(rep.failed_notes) < 20 and not kinds[-1].startswith("no"):
                detail = f"{off * 1e3:.1f} mm off, dz {dz * 1e3:+.1f} mm"
                rep.failed_notes.append((kinds[-1], kb.pitch_name(p), hand, finger, n["start_s"], detail))
        if not [kind for kind in kinds if not kind.endswith("(hold)")]:
            rep.correct += 1
        for kind in kinds:
            store = rep.causes if kind.endswith("(hold)") else rep.failures
            store[kind] = store.get(kind, 0) + 1
    rep.seconds["checks"] = time.perf_counter() - t0
    return rep


def animate_file(path, hand_size="M", fps=30, optimise_poses=True):
    """Animate ``path`` in an empty scene: (load result, its piano_performance.json record)."""
    import bpy

    from piano_anim.blender import performance

    bpy.ops.wm.read_homefile(use_empty=True)
    result = performance.load(
        bpy.context, str(path), hand_size=hand_size, frame_rate=fps, optimise_poses=optimise_poses, verbose=False
    )
    return result, json.loads(bpy.data.texts[performance.TEXT_JSON].as_string())


def evaluate_file(path, hand_size="M", fps=30, grid_step=1, optimise_poses=True) -> FileReport:
    """Animate ``path`` in an empty scene and check it."""
    t0 = time.perf_counter()
    result, record = animate_file(path, hand_size, fps, optimise_poses)
    load_s = time.perf_counter() - t0
    rep = evaluate_loaded(result, record, grid_step=grid_step)
    rep.released_early = int(result.pipeline.motion.report["notes_released_early"])
    rep.seconds = {"animate": load_s, **rep.seconds}
    return rep


# --- the command line ------------------------------------------------------------------
def shared_files():
    return sorted(glob.glob(os.path.join(SHARED, "**", "*.mid"), recursive=True))


def collection(path):
    base = os.path.basename(path)
    if "beringer" in path:
        for kind in ("arpeggios", "broken_chords", "scales"):
            if base.startswith(kind):
                return f"Beringer {kind.replace('_', ' ')}"
        return "Beringer"
    if "pianobooster" in path:
        return "Piano Booster"
    if "pianoplayer" in path:
        return "pianoplayer"
    return "other"


def _fmt_mm(v):
    return "-" if v == float("inf") else f"{v:.1f}"


def print_table(reports, out=sys.stdout):
    head = (
        f"{'file':42s} {'notes':>6s} {'ok':>6s} {'share':>7s} {'nofing':>6s} {'notdn':>5s} {'offkey':>6s} "
        f"{'height':>6s} {'keyNoN':>6s} {'sink':>5s} {'sinkmm':>6s} {'limit':>5s} {'limdeg':>6s} "
        f"{'tipmm':>6s} {'LRmm':>6s} {'palmmm':>6s} {'s':>5s}"
    )
    print(head, file=out)
    for r in reports:
        f = r.failures
        print(
            f"{os.path.basename(r.path)[:42]:42s} {r.notes:6d} {r.correct:6d} {r.share:7.2%} "
            f"{f.get('no finger', 0):6d} {f.get('key not down', 0):5d} {f.get('off key', 0):6d} "
            f"{f.get('height', 0):6d} {r.keys_without_note:6d} {r.sink_samples:5d} {r.max_sink_mm:6.1f} "
            f"{r.limit_samples:5d} {r.max_limit_excess_deg:6.1f} {_fmt_mm(r.min_tip_distance_mm):>6s} "
            f"{_fmt_mm(r.min_between_hands_mm):>6s} {_fmt_mm(r.min_palm_clearance_mm):>6s} "
            f"{sum(r.seconds.values()):5.1f}",
            file=out,
        )
    print(file=out)
    groups = {}
    for r in reports:
        groups.setdefault(collection(r.path), []).append(r)
    groups["all"] = list(reports)
    print(
        f"{'collection':24s} {'files':>5s} {'notes':>7s} {'correct':>7s} {'share':>8s}  failures  "
        f"keys-without-note  sink samples (other key; IK target in the key too)  limit samples  min tip mm  min L-R mm  "
        f"min palm mm",
        file=out,
    )
    for name, rs in groups.items():
        n = sum(r.notes for r in rs)
        c = sum(r.correct for r in rs)
        kinds = {}
        for r in rs:
            for k, v in list(r.failures.items()) + list(r.causes.items()):
                kinds[k] = kinds.get(k, 0) + v
        print(
            f"{name:24s} {len(rs):5d} {n:7d} {c:7d} {c / max(n, 1):8.2%}  {kinds or '-'}  "
            f"{sum(r.keys_without_note for r in rs)}  {sum(r.sink_samples for r in rs)} "
            f"({sum(r.sink_other_key for r in rs)}; target too {sum(r.sink_target_too for r in rs)})  "
            f"{sum(r.limit_samples for r in rs)}  "
            f"{_fmt_mm(min(r.min_tip_distance_mm for r in rs))}  "
            f"{_fmt_mm(min(r.min_between_hands_mm for r in rs))}  "
            f"{_fmt_mm(min(r.min_palm_clearance_mm for r in rs))}",
            file=out,
        )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*")
    ap.add_argument("--all", action="store_true", help="every shared MIDI file (../shared/data/**/*.mid)")
    ap.add_argument("--hand-size", default="M")
    ap.add_argument("--fps", type=int, default=30)
    ap.add_argument("--grid-step", type=int, default=1, help="frames between grid samples")
    ap.add_argument("--no-optimise", action="store_true", help="skip the key-pose optimisation (faster)")
    ap.add_argument("--json", help="write the reports here")
    ap.add_argument("--details", action="store_true", help="print failed notes, sinks and limits per file")
    args = ap.parse_args(argv)
    files = list(args.files) + (shared_files() if args.all else [])
    if not files:
        ap.error("give MIDI files or --all")
    reports = []
    for path in files:
        rep = evaluate_file(path, args.hand_size, args.fps, args.grid_step, not args.no_optimise)
        reports.append(rep)
        print(
            f"{os.path.basename(path)}: {rep.correct}/{rep.notes} {rep.failures or ''} "
            f"keys-without-note {rep.keys_without_note} sink {rep.sink_samples} limit {rep.limit_samples} "
            f"({sum(rep.seconds.values()):.1f} s)",
            file=sys.stderr,
            flush=True,
        )
        if args.details:
            for fn in rep.failed_notes:
                print("   note", fn, file=sys.stderr)
            for sk in rep.sinks[:6]:
                print("   sink", sk, file=sys.stderr)
            print("   closest pads", f"{rep.min_tip_distance_mm:.1f} mm", rep.min_tip_pair, file=sys.stderr)
            if rep.limit_worst:
                print("   worst joint", rep.limit_worst, file=sys.stderr)
            if rep.keys_without_note_pitches:
                print("   keys down without a note:", rep.keys_without_note_pitches, file=sys.stderr)
    print_table(reports)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{**asdict(r), "share": r.share} for r in reports], fh, indent=1, default=str)
    return reports


if __name__ == "__main__":
    main()
