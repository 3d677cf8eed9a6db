"""The notices of a performance (score.model.Notice: what the importer left out, what the
fingering moved to the other hand, rolled or left out) told in one line of counts by kind.
Their full text stays in the .blend's ``piano_performance.json`` and in the log at INFO."""

import logging
from collections import Counter

log = logging.getLogger(__name__)

# What the summary says of each kind after its count ({s}: the plural's "s").
PHRASES = {
    "moved": "note{s} moved to the other hand",
    "rolled": "note{s} rolled (struck just after the rest of the chord)",
    "left_out": "note{s} left out",
    "ignored": "note{s} ignored",
    "out_of_range": "note{s} outside A0-C8 skipped",
    "restruck": "note{s} re-struck before the note-off",
    "unterminated": "note{s} with no note-off",
    "stray_off": "note-off{s} with no sounding note",
    "zero_length": "zero-length note{s}",
    "unison": "doubled note{s} played as one",
    "finger_dropped": "written finger{s} dropped (not playable)",
}


def summary(notices) -> str:
    """'191 notes moved to the other hand, 1 note rolled (...)': the count of each kind, in
    the order the kinds first come; empty for no notices."""
    counts: Counter = Counter()
    for notice in notices:
        counts[notice.kind] += notice.count
    return ", ".join(
        f"{n} " + PHRASES.get(kind, kind.replace("_", " ")).format(s="" if n == 1 else "s")
        for kind, n in counts.items()
    )


def log_notices(notices, where: str = "") -> None:
    """The command line's report: every notice at INFO, then one line at WARNING, their
    summary and where to read them in full (``where``, or ``--verbose`` when INFO is off)."""
    if not notices:
        return
    for notice in notices:
        log.info("%s", notice.message)
    places = [where] if where else []
    if not log.isEnabledFor(logging.INFO):
        places.append("with --verbose")
    log.warning("%s%s", summary(notices), f"; details {' or '.join(places)}" if places else "")
