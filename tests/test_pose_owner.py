"""One owner for pose solving (issue 17's design): every wrist place is the posing
stage's (its key poses and their legato arrivals, posing.arrival), the motion stage only
moves between them. Fails if motion/ imports an optimiser or solves for a wrist place."""

import ast
from pathlib import Path

import numpy as np
from motion_fixtures import at_poses, performance_from, posed

from piano_anim.motion.build import build_motion

MOTION = Path(__file__).resolve().parents[1] / "motion"
# optimisers, and the least-squares / normal-equation solves a Levenberg-Marquardt makes
SOLVERS = {"optimize", "least_squares", "minimize", "lstsq", "solve", "pinv", "root", "curve_fit"}


def _solver_uses(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.startswith("scipy"))
        elif isinstance(node, ast.ImportFrom):
            if (node.module or "").startswith("scipy") or any(a.name in SOLVERS for a in node.names):
                yield node.module or ""
            if (node.module or "").endswith("arrival") and any(a.name == "legato_arrivals" for a in node.names):
                yield "legato_arrivals"
        elif isinstance(node, ast.Attribute) and node.attr in SOLVERS:
            yield node.attr


def test_motion_imports_no_optimiser_and_solves_no_wrist_place():
    found = {p.name: sorted(set(_solver_uses(ast.parse(p.read_text())))) for p in sorted(MOTION.glob("*.py"))}
    assert len(found) > 10 and not any(found.values()), {k: v for k, v in found.items() if v}


def test_the_wrist_arrives_where_posing_puts_it():
    """C major up, legato, 1 2 3 1: the middle finger holds E4 into the thumb's F4, whose
    pose it cannot reach, so posing gives F4's pose an arrival (KeyPose.arrival) and the
    motion's wrist is there at F4's onset; without it (every arrival None) the wrist is
    at F4's pose. Motion itself places the wrist nowhere else."""
    step = 0.4
    notes = [(p, step * i, step * (i + 1), 80, "R") for i, p in enumerate([60, 62, 64, 65, 67, 69, 71, 72])]
    plan = posed(performance_from(notes))
    poses = plan.hands["R"].optimised
    assert poses[3].technique == "thumb_under" and poses[3].arrival is not None and poses[0].arrival is None

    def wrist_at(motion, t):
        c = motion.hands["R"].wrist_location
        return np.array([np.interp(t, c.times, c.values[:, d]) for d in range(3)])

    onset = 3 * step
    arrival, pose = np.array(poses[3].arrival.position), np.array(poses[3].wrist.position)
    assert np.linalg.norm(arrival - pose) > 0.01
    np.testing.assert_allclose(wrist_at(build_motion(plan), onset), arrival, atol=1e-9)
    np.testing.assert_allclose(wrist_at(build_motion(at_poses(plan)), onset), pose, atol=1e-9)
