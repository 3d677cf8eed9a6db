"""Fingered score out (piano-anim finger SCORE -o OUT.musicxml|.mxl), fingers fixed by the
user (--fix) or given in a PIG file, and the planner keeping written fingers."""

import re
import zipfile
from xml.etree import ElementTree as ET

import pytest
from musicxml_builder import backup, barline, note, score, voltas, write

from piano_anim.cli import main
from piano_anim.fingering.planner import plan_performance
from piano_anim.score import OptionsError, load_performance
from piano_anim.score.fingered_score import mark_fingers, write_score, written_fingers
from piano_anim.score.importer import parse_import_options
from piano_anim.score.musicxml_import import load_score


def _fingered_notes(path):
    """(pitch, onset, hand, finger) of every note read back from a fingered score."""
    return sorted((n.pitch, round(n.start, 6), n.hand, n.finger) for n in load_performance(path).notes)


def _planned(path, **options):
    imported = load_score(path, parse_import_options(**options))
    fingers = written_fingers(plan_performance(imported.performance))
    return imported, fingers


@pytest.mark.parametrize("name, out", [("bach_invention4.xml", "out.musicxml"), ("mozart_sonfacile.mxl", "out.mxl")])
def test_a_shared_score_round_trips_its_fingers(shared_data, tmp_path, name, out):
    src = shared_data / "musicxml/pianoplayer" / name
    out = tmp_path / out
    assert main(["finger", str(src), "-o", str(out)]) == 0
    imported, fingers = _planned(src)
    planned = sorted((n.pitch, round(n.start, 6), n.hand, fingers[n][1]) for n in imported.performance.notes)
    assert _fingered_notes(out) == planned  # every note read back with its planned finger
    if out.suffix == ".mxl":
        with zipfile.ZipFile(out) as zf:
            assert "META-INF/container.xml" in zf.namelist()

    # the rest of the score is as it was: the same elements, in the same order
    def tags(path):
        return [
            e.tag for e in load_score(path).score.root.iter() if e.tag not in ("notations", "technical", "fingering")
        ]

    assert tags(out) == tags(src)


def test_fingers_go_on_the_struck_note_of_a_tie_a_grace_note_and_each_chord_note(tmp_path):
    src = write(
        tmp_path / "s.musicxml",
        score(
            note("E4", 8) + note("C4", 8, tie="start"),
            note("C4", 8, tie="stop") + note("D4", grace='slash="yes"') + note("G4", 8) + note("B4", 8, chord=True),
            staves=1,
        ),
    )
    out = tmp_path / "out.musicxml"
    assert main(["finger", str(src), "-o", str(out)]) == 0
    notes = ET.parse(out).getroot().iter("note")
    written = [(n.findtext("pitch/step"), n.findtext("notations/technical/fingering")) for n in notes]
    assert [step for step, finger in written if finger] == ["E", "C", "D", "G", "B"]  # not the tied C
    assert written[2] == ("C", None)
    placements = {f.get("placement") for f in ET.parse(out).getroot().iter("fingering")}
    assert placements <= {"above", "below"}


def test_a_trilled_note_gets_the_finger_of_its_first_note_only(tmp_path):
    trill = note("E4", 8, notations="<ornaments><trill-mark/></ornaments>")
    src = write(tmp_path / "t.musicxml", score(note("C4", 4) + trill + note("G4", 4), staves=1))
    imported, fingers = _planned(src)
    e4 = [n for n in imported.performance.notes if n.pitch == 64]
    assert len(e4) >= 5 and {fingers[n][1] for n in e4} != {0}
    out = tmp_path / "out.musicxml"
    assert main(["finger", str(src), "-o", str(out)]) == 0
    written = [n.findtext("notations/technical/fingering") for n in ET.parse(out).getroot().iter("note")]
    assert written == [
        str(fingers[n][1]) for n in (imported.performance.notes[0], e4[0], imported.performance.notes[-1])
    ]


def test_a_note_played_twice_gets_each_pass_finger(tmp_path):
    # the same C played by the thumb, then (fixed) by the fourth finger: "1, 4"; its twin,
    # fingered alike on both passes, one number
    src = write(
        tmp_path / "r.musicxml",
        score(
            barline("left", '<repeat direction="forward"/>')
            + note("C4", 4)
            + note("D4", 4)
            + barline("right", '<repeat direction="backward"/>'),
            staves=1,
        ),
    )
    imported = load_score(src)
    c1, d1, c2, d2 = imported.performance.notes
    fingers = {c1: ("R", 1), d1: ("R", 2), c2: ("R", 4), d2: ("R", 2)}
    assert mark_fingers(imported, fingers) == 2
    out = tmp_path / "out.musicxml"
    write_score(imported, out)
    assert [f.text for f in ET.parse(out).getroot().iter("fingering")] == ["1, 4", "2"]
    assert [n.finger for n in load_performance(out).notes] == [1, 2, 4, 2]


def test_an_existing_fingering_is_replaced_only_when_it_differs(tmp_path):
    def fingered(pitch, text):
        return note(
            pitch, notations=f'<technical><fingering placement="below" default-y="3">{text}</fingering></technical>'
        )

    src = write(tmp_path / "f.musicxml", score(fingered("C4", "1") + fingered("D4", "3-1") + note("E4"), staves=1))
    imported = load_score(src)
    c, d, e = imported.performance.notes
    assert mark_fingers(imported, {c: ("R", 1), d: ("R", 2), e: ("R", 3)}) == 2
    out = tmp_path / "out.xml"
    write_score(imported, out)
    marks = list(ET.parse(out).getroot().iter("fingering"))
    assert [(f.text, f.get("default-y")) for f in marks] == [("1", "3"), ("2", "3"), ("3", None)]


def test_a_fingered_score_is_written_as_a_score(tmp_path):
    imported = load_score(write(tmp_path / "s.musicxml", score(note("C4"), staves=1)))
    with pytest.raises(OptionsError, match="written as .musicxml, .xml or .mxl"):
        write_score(imported, tmp_path / "out.mid")


def test_the_command_line_refuses_a_midi_file_for_a_fingered_score_in_one_line(tmp_path, small, capsys):
    assert main(["finger", str(small), "-o", str(tmp_path / "out.musicxml")]) == 2
    assert "a fingered score needs a MusicXML input" in capsys.readouterr().err


# --- fixed fingers -------------------------------------------------------------------------
def test_fix_sets_the_finger_and_the_hand_of_one_note(small):
    perf = load_performance(small, parse_import_options(fingers="R:C4@0=3, 48@0.0=5, L:D4@0.25=2"))
    got = {(n.pitch, n.start): (n.hand, n.finger) for n in perf.notes if n.finger}
    assert got == {(60, 0.0): ("R", 3), (48, 0.0): ("L", 5), (62, 0.25): ("L", 2)}
    assert [c.pitches for c in perf.chords["L"]][:2] == [(48,), (62,)]


@pytest.mark.parametrize(
    "spec, message",
    [
        ("R:C4@3.0=1", "no C4 \\(MIDI 60\\) starts within 0.05 s of 3 s"),
        ("R:C4@0=6", "bad fixed finger"),
        ("C4=1", "bad fixed finger"),
        ("X9@0=1", "not a pitch"),
    ],
)
def test_a_fix_that_matches_no_note_is_one_clear_line(small, spec, message, capsys):
    assert main(["finger", str(small), "--fix", spec]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "piano-anim finger: error:" in err
    assert re.search(message, err), err


def test_a_pig_file_gives_its_fingers_to_the_notes(tmp_path):
    from piano_anim.commands import finger

    pig = tmp_path / "in.txt"
    pig.write_text(
        "//Version: PianoFingering_v170101\n"
        "0\t0.0\t0.5\tC4\t64\t80\t0\t1\n"
        "1\t0.5\t1.0\tD4\t64\t80\t0\t0\n"
        "2\t0.0\t1.0\tC3\t64\t80\t1\t-5\n"
    )
    args = type(
        "Args", (), {"midi": str(pig), "hands": None, "tracks": None, "chord_tolerance": 0.03, "fix": "R:D4@0.5=2"}
    )
    chords, _, _ = finger._read(args, False)
    assert [(n.pitch, n.finger) for h in "RL" for c in chords[h] for n in c.notes] == [(60, 1), (62, 2), (48, 5)]


# --- the planner keeps them (once the trellis honours Note.finger) -----------------------
def test_written_fingerings_are_kept_by_the_planner(tmp_path):
    fingered = "".join(
        note(p, 4, notations=f"<technical><fingering>{f}</fingering></technical>" if f else "")
        for p, f in (("C4", 0), ("D4", 0), ("E4", 4), ("F4", 0), ("G4", 0))
    )
    src = write(tmp_path / "w.musicxml", score(fingered + backup(20) + note("C3", 20, staff=2)))
    imported, fingers = _planned(src)
    assert [fingers[n][1] for n in imported.performance.notes if n.hand == "R"][2] == 4


def test_fixed_fingers_are_kept_by_the_planner(small):
    perf = load_performance(small, parse_import_options(fingers="R:E4@0.5=5,L:C3@0=1"))
    fingers = written_fingers(plan_performance(perf))
    got = {(n.pitch, n.hand): f for n, (_, f) in fingers.items()}
    assert got[(64, "R")] == 5 and got[(48, "L")] == 1


def test_a_fingered_score_read_again_keeps_every_finger(shared_data, tmp_path):
    # the planned fingers written into the score, then one changed by hand: the planner
    # keeps the changed one and every other as written
    src = shared_data / "musicxml/pianoplayer/test_scales.xml"
    out = tmp_path / "scales.musicxml"
    assert main(["finger", str(src), "-o", str(out)]) == 0
    tree = ET.parse(out)
    first = next(tree.getroot().iter("fingering"))
    first.text = "3" if first.text != "3" else "2"
    tree.write(out)
    imported, fingers = _planned(out)
    assert all(fingers[n][1] == n.finger for n in imported.performance.notes if n.finger)


def test_a_pig_file_s_fingers_are_kept_by_the_planner(shared_data, tmp_path):
    src = shared_data / "beringer/fingering/scales_b_major-1_fingering.txt"
    out = tmp_path / "out.txt"
    assert main(["finger", str(src), "-o", str(out)]) == 0
    from piano_anim.fingering.pig import read_pig

    given = {(p.note.pitch, round(p.note.start, 6)): p.finger for p in read_pig(src) if p.finger}
    planned = {(p.note.pitch, round(p.note.start, 6)): p.finger for p in read_pig(out)}
    assert given and all(planned[k] == f for k, f in given.items())


def test_the_pipeline_and_its_options_carry_the_fixes(small):
    from piano_anim import pipeline

    with pytest.raises(OptionsError, match="bad fixed finger"):
        pipeline.Options(fingers="R:C4")
    result = pipeline.run(small, pipeline.Options(fingers="L:C4@0=1", tempo_scale=2.0), until="MIDI")
    (fixed,) = [n for n in result.performance.notes if n.finger]
    assert (fixed.pitch, fixed.hand, fixed.finger, fixed.start) == (60, "L", 1, 0.0)


def test_a_score_with_repeats_round_trips_every_pass_finger(tmp_path):
    # a run played twice, its second pass into another volta: the planner may finger the
    # two passes differently; whatever it chose comes back pass by pass
    run = "".join(note(p, 2) for p in ("C4", "D4", "E4", "F4", "G4", "A4", "B4", "C5"))
    src = write(
        tmp_path / "rep.musicxml",
        score(
            barline("left", '<repeat direction="forward"/>') + run,
            *voltas(note("D5", 16), note("G4", 16)),
            staves=1,
        ),
    )
    out = tmp_path / "out.mxl"
    assert main(["finger", str(src), "-o", str(out)]) == 0
    imported, fingers = _planned(src)
    assert len(imported.performance.notes) == 18
    planned = sorted((n.pitch, round(n.start, 6), n.hand, fingers[n][1]) for n in imported.performance.notes)
    assert _fingered_notes(out) == planned
