"""piano-anim render: animate a MIDI file (or MusicXML score) and render it to an H.264 MP4 with its sound.

Starts from an empty file, animates with ``blender.performance.load`` (the performance's
sound synthesised into a sound strip unless ``--no-audio``), renders with
``blender.render`` and shows one progress line (frames done, frames per second, time
left) instead of Blender's line a frame. scripts/render_midi.py runs the same from
``blender -b --python``. ``--export OUT.glb|OUT.fbx`` also writes the whole performance to
glTF or FBX (``blender.export``), whatever ``--frames`` renders.
"""

import argparse
import os
import sys
import tempfile
import time

from .animate import add_animation_arguments, animate, check_export, check_sound_font, export

HELP = "animate a MIDI file or MusicXML score and render it to an MP4 video (H.264, with the performance's sound)"
ENGINES = ("workbench", "cycles", "eevee")
FULL_SIZE = (1280, 720)
PREVIEW_SIZE = (480, 270)  # --preview: a seventh of the pixels of FULL_SIZE, and FXAA for 8 samples
PROGRESS_EVERY = 5.0  # s between progress lines when stderr is not a terminal


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
        if not (16 <= w <= 8192 and 16 <= h <= 8192):
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"--resolution wants WIDTHxHEIGHT such as 1280x720, not {text!r}") from None
    return (w, h)


def _positive(text):
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def add_arguments(parser):
    add_animation_arguments(parser, {"metavar": "OUT.mp4", "help": "the MP4 to write"})
    parser.add_argument("--engine", choices=ENGINES, default="workbench", help="render engine (default workbench)")
    parser.add_argument(
        "--resolution", type=_size, metavar="WxH", help="video size (default 1280x720; --preview: 480x270)"
    )
    parser.add_argument(
        "--preview", action="store_true", help="fast low-resolution render: 480x270, Workbench with FXAA"
    )
    parser.add_argument(
        "--aa",
        choices=("OFF", "FXAA", "5", "8", "11", "16", "32"),
        help="Workbench anti-aliasing samples (default 8, --preview FXAA; FXAA is the fastest smooth one)",
    )
    parser.add_argument("--samples", type=_positive, default=16, help="Cycles samples per pixel (default 16)")
    parser.add_argument("--frames", type=_positive, help="render only the first N frames")
    parser.add_argument("--blend", metavar="OUT.blend", help="also save the animated scene (its sound beside it)")


class ProgressLine:
    """Rendering progress on ``stream``: one line rewritten in place on a terminal, else
    a line every ``every`` seconds (and the last one)."""

    def __init__(self, total: int, stream=None, every: float = PROGRESS_EVERY, clock=time.monotonic):
        self.total, self.stream, self.every, self.clock = total, stream or sys.stderr, every, clock
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = clock()
        self.last = None
        self.width = 0

    def text(self, done: int) -> str:
        elapsed = max(self.clock() - self.t0, 1e-9)
        fps = done / elapsed
        left = (self.total - done) / fps if fps > 0 else 0.0
        minutes, seconds = divmod(int(round(left)), 60)
        eta = f"{minutes} min {seconds:02d} s" if minutes else f"{seconds} s"
        return f"rendering: frame {done}/{self.total}, {fps:.2f} frames/s, {eta} left"

    def update(self, done: int) -> None:
        now = self.clock()
        if self.tty:
            line = self.text(done)
            self.stream.write("\r" + line.ljust(self.width))
            self.width = len(line)
        elif self.last is None or now - self.last >= self.every or done == self.total:
            self.stream.write(self.text(done) + "\n")
            self.last = now
        else:
            return
        self.stream.flush()

    def finish(self) -> None:
        if self.tty and self.width:
            self.stream.write("\n")
            self.stream.flush()


def run(args) -> int:
    from ..notices import log_notices
    from ..score import OptionsError, PianoAnimError

    if not args.output.lower().endswith(".mp4"):
        raise OptionsError(f"the output must be an .mp4 file, not {args.output!r}")
    if args.blend and not args.blend.lower().endswith(".blend"):
        raise OptionsError(f"--blend must name a .blend file, not {args.blend!r}")
    check_sound_font(args)
    check_export(args)

    size = args.resolution or (PREVIEW_SIZE if args.preview else FULL_SIZE)
    aa = args.aa or ("FXAA" if args.preview else "8")
    engine = "workbench" if args.preview else args.engine
    out = os.path.abspath(args.output)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    blend = os.path.abspath(args.blend) if args.blend else None
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(dir=os.path.dirname(out), prefix=".piano-anim-") as tmp:
        result = animate(args, os.path.splitext(blend)[0] + ".piano.wav" if blend else os.path.join(tmp, "sound.wav"))
        t_anim = time.perf_counter() - t0
        log_notices(result.warnings, "in the .blend's piano_performance.json (notices)" if blend else "")
        import bpy

        from ..blender import render

        scene = bpy.context.scene
        export(args)  # the whole performance, whatever --frames renders
        if args.frames:
            scene.frame_end = min(scene.frame_end, scene.frame_start + args.frames - 1)
        render.setup_video(scene, size, engine, samples=args.samples, aa=aa, audio=result.audio is not None)
        if blend:
            os.makedirs(os.path.dirname(blend), exist_ok=True)
            bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
        n = scene.frame_end - scene.frame_start + 1
        progress = ProgressLine(n)
        t1 = time.perf_counter()
        try:
            written = render.render_video(scene, os.path.join(tmp, "render.mp4"), progress.update)
        finally:
            progress.finish()
        t_render = time.perf_counter() - t1
        if not os.path.isfile(written):
            raise PianoAnimError("the renderer wrote no video")
        os.replace(written, out)
    sound = "with sound" if result.audio is not None else "silent"
    print(
        f"rendered {out} ({n} frames, {size[0]}x{size[1]}, {engine}, {sound}): "
        f"animated in {t_anim:.1f} s, rendered in {t_render:.1f} s ({t_render / n:.3f} s/frame)"
    )
    return 0


def main(argv=None, prog="piano-anim render") -> int:
    """The command on its own (scripts/render_midi.py): bad input is one line on stderr
    and exit status 2."""
    from ..cli import add_verbose_argument, configure_logging
    from ..score.errors import PianoAnimError

    parser = argparse.ArgumentParser(prog=prog, description=HELP)
    add_arguments(parser)
    add_verbose_argument(parser)
    args = parser.parse_args(argv)
    configure_logging("render", args.verbose)
    try:
        return run(args)
    except (PianoAnimError, OSError) as exc:  # as cli.main: anything else keeps its traceback
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
