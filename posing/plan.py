"""Key poses of a whole performance: ``pose_performance`` (paper sections 4 and 5)."""

import time
from dataclasses import replace

import numpy as np

from ..assets.hand_size import HandSize
from ..fingering.model import FingeringPlan, HandPlan
from ..score.model import Note, Performance
from . import arpeggio, crossover
from . import constants as C
from .fingertips import chord_targets
from .kinematics import hand_model, mirror_points, mirror_rotation
from .model import HandPoses, KeyPose, MotionCost, PosePlan, WristPose
from .optimise import Problem, make_feasible, motion, optimise
from .wrist import eq5_weights, initial_pose


def _key_poses(chords, tips, instructed, pos, rot, technique, left, holding=None):
    if left:  # back from the right-hand frame the poses were computed in
        pos, rot = mirror_points(pos), mirror_rotation(rot)
    holding = holding or [()] * len(chords)
    return tuple(
        KeyPose(
            source=fc,
            wrist=WristPose(tuple(map(float, p)), tuple(map(float, r))),
            fingertips=tuple(tuple(map(float, t)) for t in tip),
            instructed=tuple(bool(b) for b in ins),
            technique=tech,
            holding=hold,
        )
        for fc, tip, ins, p, r, tech, hold in zip(chords, tips, instructed, pos, rot, technique, holding)
    )


def still_down(chords) -> list[list[tuple[int, int]]]:
    """Per chord: (chord struck in, finger) of each earlier note of the hand whose key is
    still down at its onset (it ends later than HELD_INTO before it) and that the
    fingering does not already hold there (``FingeredChord.held``): the last note each
    finger struck, where that finger plays nothing in the chord and its key is not struck
    again by it."""
    out: list[list[tuple[int, int]]] = []
    last: dict[int, tuple[int, Note]] = {}  # finger -> (chord, note) it struck last
    for i, fc in enumerate(chords):
        onset = fc.chord.start
        busy, struck = fc.instructed, set(fc.chord.pitches)
        out.append(
            [
                (j, f)
                for f, (j, n) in sorted(last.items())
                if f not in busy and n.end > onset - C.HELD_INTO and n.pitch not in struck
            ]
        )
        for n, f in zip(fc.chord.notes, fc.fingers):
            last[f] = (i, n)
    return out


def _hold_keys(problem: Problem, pos, infeasible, chords):
    """The keys still down at each key pose (``still_down``) added to its constraints
    where a wrist near the pose meets them with the chord's own (Levenberg-Marquardt and
    SLSQP from ``pos``, as ``make_feasible``); a chord that cannot keeps its pose and
    lets them go (motion lifts them before the wrist takes them out of reach). Returns
    (the problem with those constraints, positions, the held notes per chord)."""
    down = still_down(chords)
    tips, instructed = problem.tips.copy(), problem.instructed.copy()
    for i, held in enumerate(down):
        for j, f in held:
            tips[i, f - 1], instructed[i, f - 1] = problem.tips[j, f - 1], True
    rows = np.flatnonzero([bool(h) for h in down] & ~infeasible)
    if not len(rows):
        return problem, pos, [()] * len(chords)
    sub = Problem(
        problem.model,
        tips[rows],
        instructed[rows],
        problem.pitch[rows].copy(),
        problem.roll[rows].copy(),
        problem.yaw_offset[rows].copy(),
        problem.weights,
    )
    sub_pos, unmet = make_feasible(sub, pos[rows], turns=False)
    kept = rows[~unmet]
    for name in ("pitch", "roll", "yaw_offset"):
        getattr(problem, name)[kept] = getattr(sub, name)[~unmet]
    pos = pos.copy()
    pos[kept] = sub_pos[~unmet]
    lost = np.setdiff1d(np.arange(len(chords)), kept)
    tips[lost], instructed[lost] = problem.tips[lost], problem.instructed[lost]
    held = [()] * len(chords)
    for i in kept:
        held[i] = tuple((n, f) for j, f in down[i] for n, g in zip(chords[j].chord.notes, chords[j].fingers) if g == f)
    return replace(problem, tips=tips, instructed=instructed), pos, held


def pose_hand(plan: HandPlan, size: HandSize, optimise_poses=True) -> HandPoses:
    """Initial (section 4) and optimised (section 5) key poses of one hand."""
    model = hand_model(size)
    chords = plan.chords
    empty = MotionCost(0.0, 0.0, 0.0)
    if not chords:
        return HandPoses(plan.hand, (), (), empty, empty)
    targets = [chord_targets(model, fc) for fc in chords]
    tips = np.array([t for t, _, _ in targets])
    instructed = np.array([i for _, i, _ in targets])
    pitch = np.array([p for _, _, p in targets])
    left = plan.hand == "L"
    tips_r = mirror_points(tips) if left else tips  # the left hand is the right one mirrored
    pos, rot = initial_pose(model, size, tips_r, instructed)
    yaw_offset = np.zeros(len(chords))
    technique = [""] * len(chords)
    arpeggio.apply(model, chords, tips_r, pos, rot, technique)
    crossover.apply(model, chords, tips_r, instructed, pitch, pos, rot, yaw_offset, technique)
    tips = mirror_points(tips_r) if left else tips_r
    problem = Problem(model, tips_r, instructed, rot[:, 0], rot[:, 1], yaw_offset, eq5_weights(size))
    every = np.arange(len(chords))
    pos0, infeasible = make_feasible(problem, pos)
    rot0 = problem.rotation(pos0, every)[0]
    holding, pos_h, held = _hold_keys(problem, pos0, infeasible, chords)
    pos1 = optimise(holding, pos_h, infeasible) if optimise_poses else pos_h
    rot1 = holding.rotation(pos1, every)[0]
    tips1 = mirror_points(holding.tips) if left else holding.tips
    return HandPoses(
        plan.hand,
        _key_poses(chords, tips, instructed, pos0, rot0, technique, left),
        _key_poses(chords, tips1, holding.instructed, pos1, rot1, technique, left, held),
        MotionCost(*motion(pos0, rot0)),
        MotionCost(*motion(pos1, rot1)),
        tuple(int(i) for i in np.nonzero(infeasible)[0]),
    )


def pose_performance(
    performance: Performance, fingering_plan: FingeringPlan, size: HandSize, optimise_poses=True
) -> PosePlan:
    """Key poses of both hands of a fingered performance. ``performance`` is the one the
    fingering was planned from; the plan holds it as played (``FingeringPlan.played``),
    the notes of its key poses and those no finger plays."""
    start = time.perf_counter()
    played = fingering_plan.played(performance)
    notes = set(played.notes)
    stray = [n for hp in fingering_plan.hands.values() for fc in hp.chords for n in fc.chord.notes if n not in notes]
    if stray:
        raise ValueError(
            f"the fingering plan strikes notes the performance does not have (first: {stray[0]}); "
            "pose the performance the fingering was planned from"
        )
    hands = {h: pose_hand(p, size, optimise_poses) for h, p in fingering_plan.hands.items()}
    return PosePlan(hands, size, played, time.perf_counter() - start)
