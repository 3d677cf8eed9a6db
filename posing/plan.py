"""Key poses of a whole performance: ``pose_performance`` (paper sections 4 and 5)."""

import time
from dataclasses import replace

import numpy as np

from ..assets.hand_size import HandSize
from ..fingering.model import FingeringPlan, HandPlan
from ..score.model import Performance
from . import arpeggio, crossover
from . import constants as C
from .arrival import with_arrivals
from .fingertips import chord_targets
from .kinematics import hand_model, mirror_points, mirror_rotation
from .model import HandPoses, KeyPose, MotionCost, PosePlan, WristPose
from .optimise import Problem, make_feasible, motion, optimise
from .wrist import eq5_weights, initial_pose


def _key_poses(chords, tips, instructed, pos, rot, technique, left):
    if left:  # back from the right-hand frame the poses were computed in
        pos, rot = mirror_points(pos), mirror_rotation(rot)
    return tuple(
        KeyPose(
            source=fc,
            wrist=WristPose(tuple(map(float, p)), tuple(map(float, r))),
            fingertips=tuple(tuple(map(float, t)) for t in tip),
            instructed=tuple(bool(b) for b in ins),
            technique=tech,
        )
        for fc, tip, ins, p, r, tech in zip(chords, tips, instructed, pos, rot, technique)
    )


def _pose_again(problem: Problem, size, tips, instructed):
    """Chords of ``problem`` with new targets ``tips`` and ``instructed`` fingers posed
    from scratch (section 4's pose, then make_feasible): a function that gives chord
    ``i`` of ``problem`` the pitch and roll of that pose and the yaw make_feasible found
    for its chord ``k``; their poses; out of reach."""
    pos0, rot = initial_pose(problem.model, size, tips, instructed)
    trial = Problem(problem.model, tips, instructed, rot[:, 0], rot[:, 1], np.zeros(len(tips)), problem.weights)
    reached, out = make_feasible(trial, pos0)

    def take_turn(i, k):
        problem.pitch[i], problem.roll[i], problem.yaw_offset[i] = rot[k, 0], rot[k, 1], trial.yaw_offset[k]

    return take_turn, reached, out, trial


def _between_black_keys(problem: Problem, size, chords, left, technique, pos, infeasible) -> None:
    """Chords out of reach (``infeasible``) with white keys near black ones, tried again
    with those white keys struck further in, between the black keys
    (fingertips.contact_points' ``between_black``); where that is in reach, its targets,
    pose and feasibility replace the chord's in ``problem``, ``pos`` and ``infeasible``."""
    model = problem.model
    idx = [int(i) for i in np.nonzero(infeasible)[0] if not technique[i]]
    if not idx:
        return
    tips = np.array([chord_targets(model, chords[i], between_black=True)[0] for i in idx])
    tips = mirror_points(tips) if left else tips
    moved = np.abs(tips - problem.tips[idx]).max(axis=(1, 2)) > 1e-9
    idx, tips = [i for i, m in zip(idx, moved) if m], tips[moved]
    if not idx:
        return
    take_turn, reached, out, _ = _pose_again(problem, size, tips, problem.instructed[idx])
    for k, i in enumerate(idx):
        if not out[k]:
            problem.tips[i], pos[i], infeasible[i] = tips[k], reached[k], False
            take_turn(i, k)


def _let_go_for_the_palm(problem: Problem, size, chords, left, pos, infeasible) -> Problem:
    """Chords whose held keys keep the palm lower than PALM_CLEARANCE by more than
    REACH_MARGIN (``Problem.palm_slack``: a stretch the hand makes flat, its palm in the
    keys) posed again with the keys they hold let go (their fingers free; motion lets a
    key up once its finger no longer reaches it, ``arrival.last_chord``): where that
    raises the palm, its targets, pose and chord (without the held notes) replace the
    chord's in ``problem``, ``pos``, ``infeasible`` and ``chords``. Returns the problem
    (a new one if any chord changed: its instructed fingers do)."""
    model = problem.model
    idx = [int(i) for i in np.flatnonzero(problem.palm_slack > C.REACH_MARGIN) if chords[i].held]
    if not idx:
        return problem
    lighter = [replace(chords[i], held=()) for i in idx]
    targets = [chord_targets(model, fc) for fc in lighter]
    tips = np.array([t for t, _, _ in targets])
    tips = mirror_points(tips) if left else tips
    instructed = np.array([i for _, i, _ in targets])
    take_turn, reached, out, trial = _pose_again(problem, size, tips, instructed)
    better = [k for k in range(len(idx)) if not out[k] and trial.palm_slack[k] < problem.palm_slack[idx[k]]]
    if not better:
        return problem
    tips_all, instructed_all = problem.tips.copy(), problem.instructed.copy()
    for k in better:
        i = idx[k]
        chords[i], tips_all[i], instructed_all[i] = lighter[k], tips[k], instructed[k]
        pos[i], infeasible[i] = reached[k], False
        take_turn(i, k)
        problem.palm_slack[i] = trial.palm_slack[k]
    return replace(problem, tips=tips_all, instructed=instructed_all)


def pose_hand(plan: HandPlan, size: HandSize, optimise_poses=True) -> HandPoses:
    """Initial (section 4) and optimised (section 5) key poses of one hand."""
    model = hand_model(size)
    chords = list(plan.chords)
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
    problem = Problem(model, tips_r, instructed, rot[:, 0], rot[:, 1], yaw_offset, eq5_weights(size))
    every = np.arange(len(chords))
    pos0, infeasible = make_feasible(problem, pos)
    _between_black_keys(problem, size, chords, left, technique, pos0, infeasible)
    problem = _let_go_for_the_palm(problem, size, chords, left, pos0, infeasible)
    tips_r, instructed = problem.tips, problem.instructed
    tips = mirror_points(tips_r) if left else tips_r
    pos1 = optimise(problem, pos0, infeasible) if optimise_poses else pos0
    rot0 = problem.rotation(pos0, every)[0]
    rot1 = problem.rotation(pos1, every)[0]
    return HandPoses(
        plan.hand,
        _key_poses(chords, tips, instructed, pos0, rot0, technique, left),
        _key_poses(chords, tips, instructed, pos1, rot1, technique, left),
        MotionCost(*motion(pos0, rot0)),
        MotionCost(*motion(pos1, rot1)),
        tuple(int(i) for i in np.nonzero(infeasible)[0]),
    )


def pose_performance(
    performance: Performance, fingering_plan: FingeringPlan, size: HandSize, optimise_poses=True
) -> PosePlan:
    """Key poses of both hands of a fingered performance, each optimised one with its
    legato arrival (``arrival.with_arrivals``). ``performance`` is the one the fingering
    was planned from; the plan holds it as played (``FingeringPlan.played``), the notes of
    its key poses and those no finger plays."""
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
    plan = with_arrivals(PosePlan(hands, size, played))
    return replace(plan, seconds=time.perf_counter() - start)
