"""The ``piano-anim`` command line: one subcommand per module in ``commands/``.

Building the parser imports only the light ``commands`` modules; each imports the stages it
needs when it runs, so ``--help`` and ``inspect`` start quickly.
"""

import argparse
import importlib
import logging
import os
import sys

# Subcommand name -> module in .commands exposing add_arguments(parser), run(args) -> int
# and HELP (one line).
SUBCOMMANDS = ("inspect", "finger", "scene", "plan", "animate", "render")
VERBOSITY = (logging.WARNING, logging.INFO, logging.DEBUG)  # by the count of -v
_HANDLER = "piano-anim"  # the name of the stderr handler main() puts on the package's logger


def _available():
    for name in SUBCOMMANDS:
        try:
            yield name, importlib.import_module(f".commands.{name}", __package__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__package__}.commands.{name}":
                raise


def add_verbose_argument(parser):
    parser.add_argument(
        "-v", "--verbose", action="count", default=0, help="tell every notice and each stage (-vv: more details)"
    )


def build_parser():
    parser = argparse.ArgumentParser(prog="piano-anim", description=__doc__.splitlines()[0])
    common = argparse.ArgumentParser(add_help=False)
    add_verbose_argument(common)
    sub = parser.add_subparsers(dest="command", required=True)
    for name, module in _available():
        cmd = sub.add_parser(name, help=module.HELP, description=module.HELP, parents=[common])
        module.add_arguments(cmd)
        cmd.set_defaults(run=module.run)
    return parser


def configure_logging(command: str, verbose: int = 0) -> None:
    """The package's log on stderr, one line a record: warnings (and the notices'
    summary) by default, INFO with -v, DEBUG with -vv."""
    logger = logging.getLogger(__package__)
    for old in [h for h in logger.handlers if h.get_name() == _HANDLER]:  # main() again in one process
        logger.removeHandler(old)
    handler = logging.StreamHandler(sys.stderr)
    handler.set_name(_HANDLER)
    handler.setFormatter(logging.Formatter(f"piano-anim {command}: %(message)s"))
    logger.addHandler(handler)
    logger.setLevel(VERBOSITY[min(verbose, len(VERBOSITY) - 1)])


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    configure_logging(args.command, args.verbose)
    from .score.errors import PianoAnimError  # here, not above: the score package loads numpy

    try:
        return args.run(args)
    except (PianoAnimError, OSError) as exc:
        # Bad input is the user's to fix: one clear line, exit status 2, no traceback.
        # Anything else is a bug and keeps its traceback (exit status 1).
        print(f"piano-anim {args.command}: error: {exc}", file=sys.stderr)
        return 2


def blender_crashes_at_exit() -> bool:
    """Blender 4.2 as a module (PyPI's bpy 4.2) crashes at interpreter exit once its glTF
    exporter has run, in any scene (the default cube's too; 4.5 and later do not)."""
    bpy = sys.modules.get("bpy")
    return bpy is not None and tuple(bpy.app.version[:2]) == (4, 2)


def leave(code: int) -> None:
    """Exit with ``code``; where Blender would crash on the way out (its work is written by
    then), flush and leave without Blender's exit."""
    if blender_crashes_at_exit():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


def console() -> None:
    """The ``piano-anim`` command."""
    leave(main())


if __name__ == "__main__":
    console()
