"""A character's own hand, measured from its bones: where each finger starts and how long
its three chain segments are, so the hand that is fingered, posed and rigged is the
character's (``assets.hand_geometry.hand_geometry`` builds from it, ``hand_size`` carries it).

The hand frame (the frame of ``assets.hand_geometry``: origin at the wrist joint, +y to
the fingers, +z dorsal, +x across, right hand) is found the same way on any rig, from
four points: the wrist, and the bases (MCP) of the index, middle and little fingers:
y towards the middle finger's base, z normal to the knuckle line and y (the back of the
hand), x = y x z. The left hand is measured in its mirror image, so both hands give
right-hand numbers and one ``MeasuredHand`` (their mean) holds both (the posing plans
the left hand as the right one's mirror image).
"""

from dataclasses import dataclass

import numpy as np

from .hand_geometry import REFERENCE_HAND_LENGTH
from .hand_size import REFERENCE_SPAN_CM


@dataclass(frozen=True)
class MeasuredHand:
    """Right-hand numbers in the hand frame (metres). ``bases``: per finger (thumb first)
    the head of its first chain bone (the thumb's CMC, the MCP of the others);
    ``chain_lengths``: per finger its three chain segments, joint to joint, the last to
    the tip of its bone (the pad); ``asymmetry``: the largest difference between the two
    hands' points (m), 0 for one hand."""

    bases: tuple  # 5 x (x, y, z)
    chain_lengths: tuple  # 5 x (l1, l2, l3)
    asymmetry: float = 0.0

    @property
    def hand_length(self) -> float:
        """Wrist to the middle fingertip, the finger straight along its base's direction."""
        return float(np.linalg.norm(self.bases[2]) + sum(self.chain_lengths[2]))

    @property
    def span_cm(self) -> float:
        """The span of a hand of this length in the reference proportions (the fingering's
        spans scale with it)."""
        return REFERENCE_SPAN_CM * self.hand_length / REFERENCE_HAND_LENGTH


def hand_frame(wrist, index_base, middle_base, little_base, side="R") -> np.ndarray:
    """(4, 4) the hand frame (columns x, y, z, origin; a rotation) of a hand at these
    points, in the frame they are given in (e.g. the world): z dorsal on either hand."""
    w = np.asarray(wrist, float)
    y = np.asarray(middle_base, float) - w
    y /= np.linalg.norm(y)
    z = np.cross(np.asarray(little_base, float) - np.asarray(index_base, float), y)
    z = z if side == "R" else -z
    z -= z.dot(y) * y
    z /= np.linalg.norm(z)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = np.cross(y, z), y, z, w
    return m


def measure(wrist, joints, side="R") -> MeasuredHand:
    """One hand: ``wrist`` (3,), ``joints`` (5, 4, 3): per finger (thumb first) the heads
    of its three chain bones and the tail of the last, in any one frame."""
    joints = np.asarray(joints, float)
    frame = hand_frame(wrist, joints[1, 0], joints[2, 0], joints[4, 0], side)
    inv = np.linalg.inv(frame)
    local = joints @ inv[:3, :3].T + inv[:3, 3]
    if side == "L":  # its mirror image: a right hand's numbers
        local[..., 0] *= -1
    lengths = np.linalg.norm(np.diff(joints, axis=1), axis=2)
    return MeasuredHand(
        tuple(tuple(float(c) for c in b) for b in local[:, 0]), tuple(tuple(float(v) for v in ln) for ln in lengths)
    )


def mean(hands) -> MeasuredHand:
    """The mean of measured hands (the two of a character), with their asymmetry."""
    bases = np.array([h.bases for h in hands])
    lengths = np.array([h.chain_lengths for h in hands])
    asym = float(max(np.ptp(bases, axis=0).max(), np.ptp(lengths, axis=0).max())) if len(hands) > 1 else 0.0
    return MeasuredHand(
        tuple(tuple(float(c) for c in b) for b in bases.mean(0)),
        tuple(tuple(float(v) for v in ln) for ln in lengths.mean(0)),
        asym,
    )
