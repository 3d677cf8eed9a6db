"""Write the two-staff piano scores of music21's corpus as PIG files for the hand split's
benchmark (benchmarks/data/hand_split/): upper staff right hand (channel 0), lower staff
left hand (channel 1), ties joined, grace notes left out, a key that two voices of a staff
strike together played once (held to the longer end), a steady 100 crotchets a minute.

music21 is not a dependency of piano-anim; run once where it is installed:
.venv/bin/pip install music21 && .venv/bin/python benchmarks/make_hand_split_scores.py
"""

from pathlib import Path

from music21 import corpus

OUT = Path(__file__).resolve().parent / "data" / "hand_split"
SECONDS_PER_QUARTER = 0.6
NAMES = ["C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"]
# corpus path -> (upper staff, lower staff): the parts music21 makes of the piano's staves
PIECES = {
    "beach/prayer_of_a_tired_child": ("P5-Staff1", "P5-Staff2"),
    "chopin/mazurka06-2.krn": ("spine_1", "spine_0"),
    "cpebach/h186": ("P1-Staff1", "P1-Staff2"),
    "joplin/maple_leaf_rag": ("P1-Staff1", "P1-Staff2"),
    "liliuokalani/aloha_oe": ("P6-Staff1", "P6-Staff2"),
    "schoenberg/opus19/movement2": ("P1-Staff1", "P1-Staff2"),
    "schoenberg/opus19/movement6": ("P1-Staff1", "P1-Staff2"),
    "schubert/Lindenbaum": ("P2-Staff1", "P2-Staff2"),
    "schumann_clara/opus17/movement3": ("P3-Staff1", "P3-Staff2"),
    "schumann_clara/polonaise_op1n1": ("P1-Staff1", "P1-Staff2"),
    "schumann_clara/polonaise_op1n2": ("P1-Staff1", "P1-Staff2"),
    "schumann_clara/polonaise_op1n3": ("P1-Staff1", "P1-Staff2"),
    "schumann_clara/polonaise_op1n4": ("P1-Staff1", "P1-Staff2"),
    "schumann_robert/dichterliebe_no2": ("P2-Staff1", "P2-Staff2"),
    "weber/concertino_clarinet": ("P2-Staff1", "P2-Staff2"),
}


def staff_notes(part, channel):
    for element in part.stripTies().flatten().notes:
        if element.duration.isGrace or element.quarterLength <= 0:
            continue
        start = float(element.offset) * SECONDS_PER_QUARTER
        end = start + float(element.quarterLength) * SECONDS_PER_QUARTER
        for pitch in element.pitches:
            yield start, end, int(pitch.midi), channel


def write(name, staves):
    score = corpus.parse(name)
    parts = {p.id: p for p in score.parts}
    longest: dict = {}  # (start, pitch, staff) -> end
    for channel, staff in enumerate(staves):
        for start, end, midi, _ in staff_notes(parts[staff], channel):
            key = (round(start, 4), midi, channel)
            longest[key] = max(end, longest.get(key, end))
    notes = sorted((start, end, midi, channel) for (start, midi, channel), end in longest.items())
    lines = ["//Version: PianoFingering_v170101", f"// music21 corpus: {name}; channel 0 upper staff, 1 lower"]
    for i, (start, end, midi, channel) in enumerate(notes):
        spelled = f"{NAMES[midi % 12]}{midi // 12 - 1}"
        lines.append(f"{i}\t{start:.4f}\t{end:.4f}\t{spelled}\t80\t80\t{channel}\t0")
    path = OUT / (name.replace("/", "_").removesuffix(".krn") + ".txt")
    path.write_text("\n".join(lines) + "\n")
    print(f"{path.name}: {len(notes)} notes")


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    for name, staves in PIECES.items():
        write(name, staves)
