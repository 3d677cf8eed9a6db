"""What the posing stage hands to the motion stage: one key pose per chord of a hand."""

from dataclasses import dataclass

from ..assets.hand_size import HandSize
from ..fingering.model import FingeredChord
from ..score.model import Note, Performance

# Techniques a key pose can be part of (paper sections 4.2 and 4.3).
THUMB_UNDER = "thumb_under"
FINGER_OVER = "finger_over"
ARPEGGIO = "arpeggio"


@dataclass(frozen=True, slots=True)
class WristPose:
    """The hand bone's pose in the keyboard frame of ``assets.keyboard`` (metres).

    ``rotation`` is (x, y, z) Euler XYZ in radians relative to the hand's rest pose of
    ``assets.hand_geometry`` (palm down, fingers along +y): x pitches the hand (the
    paper's Theta_z, eq. 6), y rolls it (Theta_x, eq. 7), z turns it about the vertical
    (Theta_y, eq. 5); the paper's axes map to ours as ``assets.keyboard`` explains.
    """

    position: tuple[float, float, float]
    rotation: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class KeyPose:
    """Where the hand is while one chord sounds.

    ``fingertips`` are the five pad targets (thumb first) in the keyboard frame: on the
    pressed key's surface (key down) for instructed fingers, resting above their waiting
    place for the others. ``technique`` is "" or one of the constants above. ``arrival``:
    where the wrist is at the chord's onset where that is not ``wrist`` (a key of the
    chord before held into it that the pose cannot reach: ``posing.arrival``); the motion
    stage moves on to ``wrist`` in the chord's hold.
    """

    source: FingeredChord
    wrist: WristPose
    fingertips: tuple[tuple[float, float, float], ...]
    instructed: tuple[bool, bool, bool, bool, bool]
    technique: str = ""
    arrival: WristPose | None = None

    @property
    def hand(self) -> str:
        return self.source.chord.hand

    @property
    def notes(self) -> tuple[Note, ...]:
        """The notes this pose strikes, as the performance plays them (``PosePlan.performance``)."""
        return self.source.chord.notes

    @property
    def fingers(self) -> tuple[int, ...]:
        """The finger (1..5) striking each of ``notes``."""
        return self.source.fingers

    @property
    def time(self) -> float:
        return self.source.chord.start


# --- Added by the posing stage (sections 4-5): what pose_performance returns ------------


@dataclass(frozen=True, slots=True)
class MotionCost:
    """Eq. 12 over a hand's key poses, as the paper reports it (w = 1 between cm and deg)."""

    translation_cm: float
    rotation_deg: float
    total: float


@dataclass(frozen=True, slots=True)
class HandPoses:
    """One hand's key poses, one per chord of its ``fingering.model.HandPlan`` (same
    order): ``initial`` from section 4, ``optimised`` after section 5 (what the motion
    stage animates). ``infeasible`` are indices of chords no pose can play as fingered
    (e.g. a span beyond the hand): they keep the closest pose, which breaks c1/c2 least."""

    hand: str
    initial: tuple[KeyPose, ...]
    optimised: tuple[KeyPose, ...]
    cost_before: MotionCost
    cost_after: MotionCost
    infeasible: tuple[int, ...] = ()


@dataclass(frozen=True)
class PosePlan:
    """Everything the motion stage plays: the key poses of both hands, the hand they were
    solved for, and the performance as the fingering plays it (``FingeringPlan.played``),
    whose notes are the very notes of the key poses plus those no finger plays."""

    hands: dict[str, HandPoses]  # "R", "L"
    hand_size: HandSize
    performance: Performance
    seconds: float = 0.0  # time the posing and optimisation took

    @property
    def hand_span_cm(self) -> float:
        return self.hand_size.span_cm

    def figures(self) -> dict:
        """The report: motion cost before and after optimisation and the reductions."""
        t0 = sum(h.cost_before.translation_cm for h in self.hands.values())
        t1 = sum(h.cost_after.translation_cm for h in self.hands.values())
        r0 = sum(h.cost_before.rotation_deg for h in self.hands.values())
        r1 = sum(h.cost_after.rotation_deg for h in self.hands.values())
        c0 = sum(h.cost_before.total for h in self.hands.values())
        c1 = sum(h.cost_after.total for h in self.hands.values())
        pct = lambda a, b: round(100 * (a - b) / a, 2) if a > 0 else 0.0  # noqa: E731
        return {
            "chords": {h: len(p.optimised) for h, p in self.hands.items()},
            "translation_cm_before": round(t0, 3),
            "translation_cm_after": round(t1, 3),
            "translation_reduction_pct": pct(t0, t1),
            "rotation_deg_before": round(r0, 3),
            "rotation_deg_after": round(r1, 3),
            "rotation_reduction_pct": pct(r0, r1),
            "total_cost_before": round(c0, 3),
            "total_cost_after": round(c1, 3),
            "total_cost_reduction_pct": pct(c0, c1),
            "infeasible_chords": [
                {
                    "hand": h,
                    "index": i,
                    "time_s": round(p.optimised[i].time, 4),
                    "pitches": list(p.optimised[i].source.chord.pitches),
                }
                for h, p in self.hands.items()
                for i in p.infeasible
            ],
            "seconds": round(self.seconds, 3),
        }
