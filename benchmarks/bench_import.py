"""Import time of long MIDI files (tracks with hands, and one track needing the split) and
of long MusicXML scores (two staves, chords and ties; .musicxml and .mxl).

Run: .venv/bin/python benchmarks/bench_import.py
"""

import tempfile
import zipfile
from pathlib import Path

import mido
from synthetic import best_of, two_hand_piece

from piano_anim.score import load_performance

SCALE = ("C", "D", "E", "F", "G", "A", "B")


def _note(step, octave, duration, staff, voice, chord=False, tie=""):
    tie_el = f'<tie type="{tie}"/>' if tie else ""
    return (
        f"<note>{'<chord/>' if chord else ''}<pitch><step>{step}</step><octave>{octave}</octave></pitch>"
        f"<duration>{duration}</duration>{tie_el}<voice>{voice}</voice><type>16th</type><staff>{staff}</staff></note>"
    )


def score_piece(n_notes: int, path) -> int:
    """A MusicXML score of about ``n_notes`` notes: sixteenth runs over quarter-note triads,
    a tie every fourth measure; the number of notes as played (ties merged)."""
    measures, count, k = [], 0, 0
    while count < n_notes:
        right = "".join(_note(SCALE[(k + i) % 7], 5 + (k + i) // 7 % 2, 1, 1, 1) for i in range(15))
        tied = k % 4 == 0
        right += _note("C", 6, 1, 1, 1, tie="start" if tied else "")
        left = "".join(_note(SCALE[(k + b + j * 2) % 7], 3, 4, 2, 5, chord=j > 0) for b in range(4) for j in range(3))
        head = "<attributes><divisions>4</divisions><staves>2</staves></attributes><sound tempo='96'/>" if not k else ""
        opening = _note("C", 6, 1, 1, 1, tie="stop") if k and (k - 1) % 4 == 0 else ""
        body = opening + right[len(opening) and right.index("</note>") + 7 :] if opening else right
        measures.append(
            f"<measure number='{k + 1}'>{head}{body}<backup><duration>16</duration></backup>{left}</measure>"
        )
        count += 16 + 12 - (1 if opening else 0)
        k += 1
    path.write_text(
        "<?xml version='1.0' encoding='UTF-8'?><score-partwise version='4.0'><part-list>"
        "<score-part id='P1'><part-name>Piano</part-name></score-part></part-list>"
        f"<part id='P1'>{''.join(measures)}</part></score-partwise>"
    )
    return count


def main():
    with tempfile.TemporaryDirectory() as tmp:
        print(f"{'file':<34}{'notes':>8}{'mido parse s':>14}{'import s':>11}{'notes/s':>11}")
        for n in (2_500, 10_000, 40_000):
            for single in (False, True):
                path = Path(tmp) / f"piece_{n}_{single}.mid"
                count = two_hand_piece(n, path, single_track=single)
                parse, _ = best_of(lambda path=path: mido.MidiFile(path))
                total, _ = best_of(lambda path=path: load_performance(path))
                label = f"{n} notes, {'1 track (split)' if single else 'RH/LH tracks'}"
                print(f"{label:<34}{count:>8}{parse:>14.3f}{total:>11.3f}{count / total:>11.0f}")
        print(f"\n{'score':<34}{'notes':>8}{'import s':>11}{'notes/s':>11}")
        for n in (2_500, 10_000, 40_000):
            path = Path(tmp) / f"score_{n}.musicxml"
            score_piece(n, path)
            mxl = path.with_suffix(".mxl")
            with zipfile.ZipFile(mxl, "w", zipfile.ZIP_DEFLATED) as zf:
                zf.writestr(
                    "META-INF/container.xml",
                    "<container><rootfiles><rootfile full-path='s.musicxml'/></rootfiles></container>",
                )
                zf.write(path, "s.musicxml")
            for p in (path, mxl):
                total, perf = best_of(lambda p=p: load_performance(p))
                label = f"{n} notes, 2 staves {p.suffix}"
                print(f"{label:<34}{len(perf.notes):>8}{total:>11.3f}{len(perf.notes) / total:>11.0f}")


if __name__ == "__main__":
    main()
