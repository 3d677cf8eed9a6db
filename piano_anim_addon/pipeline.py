"""MIDI file or MusicXML score -> everything the Blender layer writes, without Blender: the one place the
pure stages run, in order.

    score (load_performance, then the tempo scale) -> fingering (plan_performance)
    -> posing (pose_performance: the key poses and the performance as played)
    -> motion (build_motion)

``run(path, Options(...))`` returns a ``PipelineResult``; the add-on's
``blender.performance.load`` (and through it the operator, the evaluator and
bench_animate), the command line and the benchmarks call it (``run_performance`` for a
performance already read; ``until=`` a stage to stop there). ``Options`` checks its
values when made, so bad options fail before any work.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .assets.hand_size import HandSize, hand_size
from .score.constants import CHORD_TOLERANCE
from .score.errors import OptionsError
from .score.importer import ImportOptions, load_performance, parse_import_options
from .score.model import Notice, Performance

if TYPE_CHECKING:  # the stages' own modules load scipy and networkx (see run)
    from .fingering.model import FingeringPlan
    from .motion.model import PerformanceMotion
    from .posing.model import PosePlan

MIN_FPS, MAX_FPS = 1, 240
MIN_TEMPO_SCALE, MAX_TEMPO_SCALE = 0.1, 10.0
STAGES = ("MIDI", "fingering", "poses", "motion")


@dataclass(frozen=True)
class Options:
    """How to animate a file. ``hand_size``: S, M, L, a span in cm or a HandSize (a
    HandSize once made); ``fps``: the frame rate the motion is sampled for;
    ``tempo_scale``: 2 plays twice as fast; ``hands`` / ``tracks`` / ``chord_tolerance`` /
    ``fingers`` (fixed fingers): as ``score.importer.parse_import_options`` reads them; ``optimise_poses`` False skips
    the key-pose optimisation (paper section 5): faster, for previews."""

    hand_size: HandSize | str | float = "M"
    fps: int = 30
    tempo_scale: float = 1.0
    hands: str = ""
    tracks: str = ""
    chord_tolerance: float = CHORD_TOLERANCE
    optimise_poses: bool = True
    fingers: str = ""
    import_options: ImportOptions = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if isinstance(self.fps, bool) or not (isinstance(self.fps, int) and MIN_FPS <= self.fps <= MAX_FPS):
            raise OptionsError(f"the frame rate must be a whole number from {MIN_FPS} to {MAX_FPS}, not {self.fps!r}")
        if not (isinstance(self.tempo_scale, int | float) and MIN_TEMPO_SCALE <= self.tempo_scale <= MAX_TEMPO_SCALE):
            raise OptionsError(
                f"the tempo scale must be between {MIN_TEMPO_SCALE:g} and {MAX_TEMPO_SCALE:g}, not {self.tempo_scale!r}"
            )
        # frozen: the resolved values are set once, here
        object.__setattr__(self, "hand_size", hand_size(self.hand_size))
        object.__setattr__(
            self, "import_options", parse_import_options(self.hands, self.tracks, self.chord_tolerance, self.fingers)
        )


@dataclass(frozen=True)
class PipelineResult:
    """``performance``: as played (tempo-scaled, with the fingering's moved and rolled
    notes; ``poses.performance``); ``fingering``, ``poses``, ``motion``: None past the
    stage ``run`` stopped at; ``timings``: stage (STAGES) -> seconds."""

    path: str
    options: Options
    performance: Performance
    fingering: FingeringPlan | None
    poses: PosePlan | None
    motion: PerformanceMotion | None
    timings: dict[str, float]

    @property
    def hand_size(self) -> HandSize:
        return self.options.hand_size  # type: ignore[return-value]  # resolved by Options

    @property
    def warnings(self) -> tuple[Notice, ...]:
        """The fingering's notices (notes moved, rolled or left out)."""
        return tuple(self.fingering.notices) if self.fingering is not None else ()

    @property
    def notices(self) -> tuple[Notice, ...]:
        """What the importer and then the fingering decided, for the user to read."""
        return tuple(self.performance.notices) + self.warnings


def scale_tempo(perf: Performance, tempo_scale: float) -> Performance:
    """The performance played ``tempo_scale`` times as fast (2 = twice as fast)."""
    if tempo_scale == 1.0:
        return perf
    k = 1.0 / tempo_scale
    new = {n: dataclasses.replace(n, start=n.start * k, end=n.end * k) for n in perf.notes}
    chords = {
        h: tuple(dataclasses.replace(c, notes=tuple(new[n] for n in c.notes)) for c in cs)
        for h, cs in perf.chords.items()
    }
    return dataclasses.replace(
        perf,
        notes=tuple(new[n] for n in perf.notes),
        chords=chords,
        pedals=tuple(dataclasses.replace(p, start=p.start * k, end=p.end * k) for p in perf.pedals),
        tempo_map=tuple(dataclasses.replace(t, seconds=t.seconds * k) for t in perf.tempo_map),
    )


@contextmanager
def _stage(name, timings, progress):
    if progress is not None:
        progress(name)
    start = time.perf_counter()
    yield
    timings[name] = time.perf_counter() - start


def run(
    path, options: Options | None = None, progress: Callable[[str], object] | None = None, until: str = "motion"
) -> PipelineResult:
    """Every pure stage for the MIDI file or MusicXML score ``path``, up to and including ``until`` (one of
    STAGES; the results of later stages are None). ``progress(stage)`` is called as each
    stage begins. Raises score.MidiImportError (score.ScoreImportError for a score) for a
    file that cannot be played."""
    options = options or Options()
    timings: dict[str, float] = {}
    with _stage("MIDI", timings, progress):
        performance = load_performance(path, options.import_options)
    return _play(str(path), performance, options, progress, until, timings)


def run_performance(
    performance: Performance,
    options: Options | None = None,
    progress: Callable[[str], object] | None = None,
    until: str = "motion",
) -> PipelineResult:
    """``run`` from a performance already read (as score.load_performance returns it)."""
    return _play(performance.source, performance, options or Options(), progress, until, {})


def _play(path, performance, options, progress, until, timings) -> PipelineResult:
    # the stages load scipy and networkx: only when a file is animated, not when the
    # add-on registers or the command line builds its parser
    from .fingering.planner import plan_performance
    from .motion.build import build_motion
    from .posing.plan import pose_performance

    if until not in STAGES:
        raise OptionsError(f"until must be one of {', '.join(STAGES)}, not {until!r}")
    last = STAGES.index(until)
    size = options.hand_size
    written = scale_tempo(performance, options.tempo_scale)
    fingering = poses = motion = None
    if last >= STAGES.index("fingering"):
        with _stage("fingering", timings, progress):
            fingering = plan_performance(written, size)
    if last >= STAGES.index("poses"):
        with _stage("poses", timings, progress):
            poses = pose_performance(written, fingering, size, optimise_poses=options.optimise_poses)
    if last >= STAGES.index("motion"):
        with _stage("motion", timings, progress):
            motion = build_motion(poses, float(options.fps))
    if fingering is None:
        return PipelineResult(path, options, written, None, None, None, timings)
    played = poses.performance if poses is not None else fingering.played(written)
    return PipelineResult(path, options, played, fingering, poses, motion, timings)
