"""Small MusicXML scores written in tests: a note, a measure, a part, a score."""

from pathlib import Path

HEAD = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<!DOCTYPE score-partwise PUBLIC "-//Recordare//DTD MusicXML 4.0 Partwise//EN" '
    '"http://www.musicxml.org/dtds/partwise.dtd">\n'
)


def note(
    pitch="C4",
    duration=4,
    *,
    staff=1,
    voice=1,
    chord=False,
    grace="",
    tie="",
    notations="",
    rest=False,
    extra="",
):
    """One <note>: ``pitch`` like 'C4', 'F#3', 'Bb2'; ``duration`` in divisions (0 for a
    grace note); ``grace`` the <grace> element's attributes ('slash="yes"') or '' for
    none; ``tie`` 'start', 'stop' or 'start stop'."""
    parts = ["<note>"]
    if grace or grace == " ":
        parts.append(f"<grace {grace}/>")
    if chord:
        parts.append("<chord/>")
    if rest:
        parts.append("<rest/>")
    else:
        step, accidental, octave = pitch[0], pitch[1:-1], pitch[-1]
        alter = {"#": 1, "b": -1, "": 0}[accidental]
        parts.append(f"<pitch><step>{step}</step><alter>{alter}</alter><octave>{octave}</octave></pitch>")
    if not grace:
        parts.append(f"<duration>{duration}</duration>")
    parts += [f'<tie type="{t}"/>' for t in tie.split()]
    parts.append(f"<voice>{voice}</voice><type>quarter</type><staff>{staff}</staff>")
    ties = "".join(f'<tied type="{t}"/>' for t in tie.split())
    if notations or ties:
        parts.append(f"<notations>{ties}{notations}</notations>")
    parts.append(extra + "</note>")
    return "".join(parts)


def backup(duration):
    return f"<backup><duration>{duration}</duration></backup>"


def direction(content, sound=""):
    sound_el = f"<sound {sound}/>" if sound else ""
    inner = f"<direction-type>{content}</direction-type>" if content else ""
    return f'<direction placement="below">{inner}{sound_el}</direction>'


def barline(location, content):
    return f'<barline location="{location}">{content}</barline>'


def voltas(first, second):
    """Two measures: ``first`` in volta 1 ending with a backward repeat, ``second`` in volta 2."""
    return [
        barline("left", '<ending number="1" type="start"/>')
        + first
        + barline("right", '<ending number="1" type="stop"/><repeat direction="backward"/>'),
        barline("left", '<ending number="2" type="start"/>')
        + second
        + barline("right", '<ending number="2" type="discontinue"/>'),
    ]


def score(*measures, staves=2, divisions=4, parts=None, tempo=None):
    """A score-partwise of one piano part of ``staves`` staves (or ``parts``: a list of
    (part-list entry, measures) pairs), ``divisions`` per quarter; the first measure
    carries the attributes (and ``tempo``, a <sound tempo>)."""
    attributes = f"<attributes><divisions>{divisions}</divisions><staves>{staves}</staves></attributes>"
    sound = f"<sound tempo='{tempo}'/>" if tempo else ""
    if parts is None:
        parts = [("<score-part id='P1'><part-name>Piano</part-name></score-part>", measures)]
    part_list = "".join(entry for entry, _ in parts)
    body = ""
    for k, (_, ms) in enumerate(parts, 1):
        body += f"<part id='P{k}'>"
        for i, m in enumerate(ms, 1):
            body += f"<measure number='{i}'>{(attributes + sound) if i == 1 else ''}{m}</measure>"
        body += "</part>"
    return f"{HEAD}<score-partwise version='4.0'><part-list>{part_list}</part-list>{body}</score-partwise>\n"


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
