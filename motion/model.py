"""What the motion stage hands to the Blender layer: sampled curves in seconds.

Every curve is a set of keys (time in seconds, value) that the keyframe writer turns into
F-curve points at ``start_frame + time * fps`` (sub-frame keys, exact at any frame rate).
"""

from dataclasses import dataclass, field

import numpy as np

# Interpolation codes as Blender's keyframe_points "interpolation" ints (0 CONSTANT, 1 LINEAR, 2 BEZIER).
CONSTANT, LINEAR, BEZIER = 0, 1, 2


def interp_rows(t, times, values):
    """Values (n, k) given at ``times`` (n,), linearly interpolated at ``t`` (m,): (m, k)."""
    return np.column_stack([np.interp(t, times, values[:, d]) for d in range(values.shape[1])])


def gradual(t, r, speed):
    """The smallest r' >= r (given at increasing times ``t``) that changes by at most
    ``speed`` per second (so a raise comes and goes smoothly): r'_k = max_j (r_j -
    speed |t_k - t_j|), in two running maxima."""
    fwd = np.maximum.accumulate(r + speed * t) - speed * t
    bwd = np.maximum.accumulate((r - speed * t)[::-1])[::-1] + speed * t
    return np.maximum(fwd, bwd)


@dataclass(frozen=True)
class Curve:
    times: np.ndarray  # shape (n,), seconds, strictly increasing
    values: np.ndarray  # shape (n,) or (n, k) for k channels keyed together
    interpolation: int = BEZIER

    def __post_init__(self):
        if len(self.times) != len(self.values):
            raise ValueError("a curve needs one value per time")
        if len(self.times) > 1 and not np.all(np.diff(self.times) > 0):
            raise ValueError("curve times must be strictly increasing")


@dataclass(frozen=True)
class HandMotion:
    """Curves that drive one hand rig (bone names of ``assets.hand_geometry``).

    wrist_location / wrist_rotation: (n, 3) in the keyboard frame / Euler radians, as in
    ``posing.model.WristPose``. fingertip_targets: finger 1..5 -> (n, 3) IK target
    positions in the keyboard frame. ik_influence: finger -> (n,) in [0, 1] (1 while
    striking, holding and releasing; lower in between, where FK takes over).
    fk_angles: bone name without side suffix (e.g. "f_index.01") -> (n, 3) Euler radians
    for the FK pose blended in where IK influence is below 1.
    """

    hand: str
    wrist_location: Curve
    wrist_rotation: Curve
    fingertip_targets: dict[int, Curve]
    ik_influence: dict[int, Curve]
    fk_angles: dict[str, Curve] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Unheld:
    """A note whose key cannot be held to its end: why, and when the key starts rising."""

    reason: str
    release_s: float


@dataclass(frozen=True)
class PerformanceMotion:
    hands: dict[str, HandMotion]  # "R", "L"
    keys: dict[int, Curve]  # MIDI pitch -> key rotation angle (radians, 0 up .. KEY_PRESS_ANGLE down)
    pedals: dict[str, Curve]  # "sustain", "sostenuto", "soft" -> 0 (up) .. 1 (down)
    duration: float  # seconds, last release plus the hands' settling time
    start: float = 0.0  # earliest key (<= 0: strikes of notes at t = 0 begin before it)
    report: dict = field(default_factory=dict)  # measured figures (motion.build), for the user
    unheld: dict = field(default_factory=dict)  # score.model.Note -> Unheld: keys rising early, and why
