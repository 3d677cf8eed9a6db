"""Checking a pose plan with the rig's own kinematics (constraints c1 and c2)."""

import numpy as np

from ..assets import hand_geometry as hg
from ..assets.hand_geometry import euler_matrices
from .kinematics import key_pose_angles


def unmet_constraints(plan, size):
    """(hand, chord, finger) of every instructed finger that the rig's forward kinematics
    does not put on its key within its joint limits, in the chords not reported
    infeasible, and the number of fingers checked."""
    bad, checked = [], 0
    for hand, poses in plan.hands.items():
        geo = hg.hand_geometry(size, hand)
        for i, pose in enumerate(poses.optimised):
            if i in poses.infeasible:
                continue
            r = euler_matrices(np.array(pose.wrist.rotation))
            for f, angles in key_pose_angles(pose, size).items():
                finger = geo.finger(f)
                pad = np.array(pose.wrist.position) + r @ hg.forward_kinematics(finger, angles)[-1]
                checked += 1
                if not hg.within_limits(finger, angles, tol_deg=0.0) or np.linalg.norm(pad - pose.fingertips[f - 1]) > 1e-4:
                    bad.append((hand, i, f))
    return bad, checked
