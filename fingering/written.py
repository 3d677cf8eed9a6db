"""Written fingerings (``score.model.Note.finger``: from the score, a PIG file or the
user's fixes) as constraints of the trellis: a layer keeps only the nodes that give each
of its notes its written finger, so the shortest path fingers the rest of the passage
around them. A written finger no playable node keeps (two notes of a chord fixed to one
finger, fingers out of order, a span beyond reach), or that the hand cannot reach from
the chord before or get away from in time, is dropped and told in a Notice."""

from dataclasses import replace
from itertools import combinations

import numpy as np

from ..assets import keyboard
from ..score.model import Note, Notice
from .constants import UNPLAYABLE
from .trellis import Trellis

KIND = "finger_dropped"


def _notice(note: Note, hand: str, why: str) -> Notice:
    return Notice(
        KIND,
        f"{hand} {keyboard.pitch_name(note.pitch)} at {note.start:.3f} s: written finger {note.finger} dropped ({why})",
    )


def moved_notice(note: Note) -> Notice:
    """A written finger dropped because its note went to the other hand (``note`` as moved)."""
    other = "L" if note.hand == "R" else "R"
    return _notice(note, other, f"the note was moved to the {note.hand} hand")


def _matches(fingers: np.ndarray, slots, wanted) -> np.ndarray:
    """Per node (M,) of a layer with node fingers ``fingers`` (M, 5): does it give every
    note slot in ``slots`` its finger in ``wanted``?"""
    ok = np.ones(len(fingers), bool)
    for slot, finger in zip(slots, wanted):
        ok &= fingers[:, slot] == finger
    return ok


def constrain(trellis: Trellis, dropped: set[int]) -> tuple[Trellis, tuple[Notice, ...]]:
    """``trellis`` with its nodes restricted to the written fingers, and a Notice per
    written finger dropped. Notes whose id is in ``dropped`` are left free; the ones this
    drops are added to it. Where a layer's written fingers cannot all be kept on a
    playable node, the most of them that can are kept (ties: the cheapest node)."""
    node = trellis.node.copy()
    notices: list[Notice] = []
    for i in np.flatnonzero(trellis.written.any(axis=1)).tolist():
        layer = trellis.layers[i]
        slots = [j for j, n in enumerate(layer.notes) if n.finger and id(n) not in dropped]
        if not slots:
            continue
        playable = node[i] < UNPLAYABLE
        options = []  # (fewer kept, cheapest node, kept slots, nodes allowed)
        for size in range(len(slots), -1, -1):
            for keep in combinations(slots, size):
                ok = playable & _matches(trellis.fingers[i], keep, [layer.notes[j].finger for j in keep])
                if ok.any():
                    options.append((-size, float(node[i][ok].min()), keep, ok))
            if options:
                break
        if not options:  # nothing playable at all: the chord's own problem, not the fixes'
            options.append((0, 0.0, (), np.ones(len(playable), bool)))
        _, _, keep, ok = min(options, key=lambda o: (o[0], o[1]))
        for j in sorted(set(slots) - set(keep)):
            note = layer.notes[j]
            dropped.add(id(note))
            same = any(layer.notes[k].finger == note.finger for k in slots if k != j)
            why = "another note of the chord has that finger" if same else "no playable hand shape gives it"
            notices.append(_notice(note, trellis.hand, why))
        node[i] = np.where(ok, node[i], np.inf)
    return replace(trellis, node=node), tuple(notices)


def unreachable(trellis: Trellis, path) -> list[int]:
    """Layers along ``path`` entered or left by an unplayable edge (a finger moved faster
    than it can, a rolled chord broken) where either end holds a written finger: the
    written fingers to drop, the later layer's first."""
    layers = np.arange(len(path) - 1)
    bad = trellis.edge[layers, path[:-1], path[1:]] >= UNPLAYABLE
    written = trellis.written.any(axis=1)
    out = []
    for i in np.flatnonzero(bad):
        for j in (i + 1, i):
            if written[j]:
                out.append(int(j))
                break
    return out


def drop_layers(trellis: Trellis, layers, dropped: set[int]) -> tuple[Notice, ...]:
    """Add the written fingers of ``layers`` to ``dropped`` (note ids), with a Notice each."""
    notices = []
    for i in layers:
        for note in trellis.layers[i].notes:
            if note.finger and id(note) not in dropped:
                dropped.add(id(note))
                notices.append(_notice(note, trellis.hand, "the hand cannot get there in time"))
    return tuple(notices)
