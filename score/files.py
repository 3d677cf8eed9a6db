"""Reading an input file's bytes, with the project's one-line errors for a missing,
unreadable, empty, oversized file or a directory (both readers, MIDI and MusicXML)."""

from pathlib import Path


def read_input(
    path, error: type[Exception], kind: str, limit: int | None = None, max_bytes: int | None = None
) -> bytes:
    """The first ``limit`` bytes of ``path`` (all when None), raising ``error`` for a file
    that is not there, not a file, empty or bigger than ``max_bytes``; ``kind`` names
    what it should be ("a MIDI file")."""
    p = Path(path)
    try:
        if max_bytes is not None and p.stat().st_size > max_bytes:
            raise error(f"{path} is {p.stat().st_size / 1e6:.0f} MB; refusing {kind} above {max_bytes >> 20} MB")
        with open(p, "rb") as fh:
            data = fh.read() if limit is None else fh.read(limit)
    except IsADirectoryError:
        raise error(f"{path} is a directory, not {kind}") from None
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from None
    if not data:
        raise error(f"{path} is empty (0 bytes)")
    return data
