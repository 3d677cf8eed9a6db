"""A fingered score: the MusicXML score read, written again with every played note's finger
as a standard ``<notations><technical><fingering>`` mark (placed above the note for the
right hand, below for the left), in .musicxml / .xml or compressed .mxl.

The finger goes on the ``<note>`` struck: the first note of a tie, each grace note, each
note of a chord. A note played on several passes (repeats) with one finger gets it once;
with different fingers it gets them all in the order played, "2, 4", which
``musicxml.fingers_of`` reads back pass by pass. A fingering already in the score stays as
it is when it says the same fingers, else its text is replaced.
"""

import os
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .errors import OptionsError
from .model import Note
from .musicxml import CONTAINER, SUFFIXES, fingers_of
from .musicxml_import import ScoreImport

MIMETYPE = "application/vnd.recordare.musicxml"
_AFTER_NOTATIONS = ("lyric", "play", "listen")  # what follows <notations> in a <note> (MusicXML's order)
_XLINK = "http://www.w3.org/1999/xlink"
_INDENT = "  "  # one level of indentation of what is added, as MuseScore writes


def written_fingers(plan) -> dict[Note, tuple[str, int]]:
    """Every note of the performance as written -> (hand, finger) that plays it, from a
    fingering.model.FingeringPlan (notes it moved or rolled: the finger of the note played)."""
    fingers = plan.finger_of()
    for r in plan.reassigned:
        if r.played is not None and r.played in fingers:
            fingers[r.note] = fingers[r.played]
    return fingers


def mark_fingers(imported: ScoreImport, fingers: dict[Note, tuple[str, int]]) -> int:
    """Write ``fingers`` (note -> (hand, finger)) into the score's tree; the number of
    <note> elements whose fingering was added or changed."""
    by_element: dict[ET.Element, list[tuple[int, str, int]]] = {}
    for note, strikes in imported.sources.items():
        if note not in fingers:
            continue
        hand, finger = fingers[note]
        for element, pass_no in strikes:
            by_element.setdefault(element, []).append((pass_no, hand, finger))
    changed = 0
    for element, plays in by_element.items():
        plays.sort()
        per_pass = tuple(f for _, _, f in plays)
        if len(set(per_pass)) == 1:
            per_pass = per_pass[:1]
        changed += _set_fingering(element, per_pass, plays[0][1])
    return changed


def _set_fingering(note: ET.Element, per_pass: tuple[int, ...], hand: str) -> bool:
    existing = next(
        (
            f
            for n in note.findall("notations")
            for f in n.iter("fingering")
            if f.get("substitution") != "yes" and f.get("alternate") != "yes"
        ),
        None,
    )
    text = ", ".join(map(str, per_pass))
    if existing is not None:
        if fingers_of(existing.text or "") == per_pass:
            return False
        existing.text = text
        return True
    fingering = ET.Element("fingering", placement="above" if hand == "R" else "below")
    fingering.text = text
    notations = note.find("notations")
    technical = notations.find("technical") if notations is not None else None
    if technical is not None:
        _insert(technical, len(technical), fingering)
    elif notations is not None:
        technical = ET.Element("technical")
        technical.append(fingering)
        _insert(notations, len(notations), technical)
    else:
        notations = ET.Element("notations")
        ET.SubElement(notations, "technical").append(fingering)
        _insert(note, next((i for i, c in enumerate(note) if c.tag in _AFTER_NOTATIONS), len(note)), notations)
    return True


def _insert(parent: ET.Element, at: int, child: ET.Element) -> None:
    """``child`` (and what it holds) into ``parent`` at ``at``, indented as its siblings
    are (when they are: a score written on one line stays so)."""
    inner = parent.text if len(parent) and parent.text is not None and not parent.text.strip() else None
    if inner is not None:
        ET.indent(child, space=_INDENT, level=len(inner.lstrip("\r\n").expandtabs(2)) // len(_INDENT))
        if at == len(parent):
            child.tail, parent[-1].tail = parent[-1].tail, inner
        else:
            child.tail = inner
    parent.insert(at, child)


def _xml_text(imported: ScoreImport) -> bytes:
    ET.register_namespace("xlink", _XLINK)
    body = ET.tostring(imported.score.root, encoding="unicode")
    prolog = imported.score.prolog
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + (prolog + "\n" if prolog else "") + body + "\n").encode()


def write_score(imported: ScoreImport, out) -> None:
    """The score's tree (as mark_fingers left it) to ``out``: .musicxml or .xml as text,
    .mxl compressed (the other files of a .mxl read kept as they were)."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in SUFFIXES:
        raise OptionsError(f"a fingered score is written as .musicxml, .xml or .mxl, not {out.name!r}")
    data = _xml_text(imported)
    out.parent.mkdir(parents=True, exist_ok=True)
    # written beside and moved over: the score read (even when it is ``out``) stays whole until then
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".part")
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # as a file written in place would be, not mkstemp's 0600
    try:
        if suffix == ".mxl":
            _write_mxl(imported, data, tmp)
        else:
            Path(tmp).write_bytes(data)
        os.replace(tmp, out)
    except BaseException:
        os.unlink(tmp)
        raise


def _write_mxl(imported: ScoreImport, data: bytes, out) -> None:
    archive = imported.score.archive
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        if archive is None:
            zout.writestr(zipfile.ZipInfo("mimetype"), MIMETYPE, compress_type=zipfile.ZIP_STORED)
            zout.writestr(
                CONTAINER,
                '<?xml version="1.0" encoding="UTF-8"?>\n<container>\n  <rootfiles>\n'
                '    <rootfile full-path="score.musicxml" media-type="application/vnd.recordare.musicxml+xml"/>\n'
                "  </rootfiles>\n</container>\n",
            )
            zout.writestr("score.musicxml", data)
            return
        with zipfile.ZipFile(archive.path) as zin:
            for info in zin.infolist():
                zout.writestr(info, data if info.filename == archive.rootfile else zin.read(info))
