"""Every MusicXML score of music21's corpus (654 files: chorales, quartets, songs, piano
pieces) read as piano-anim reads a score: how many are read, refused (with the one line
each gets) or crash (none may), their notes, the ornaments played out and the jumps
followed from words, and the time. The corpus is not shipped with piano-anim (its encodings
have their own licences): `pip install music21` anywhere, or give its corpus folder.

Run: .venv/bin/python benchmarks/musicxml_corpus.py [CORPUS_DIR]
"""

import sys
import time
import traceback
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))

from evaluate_performance import score_files

from piano_anim.score import PianoAnimError, load_performance


def main(argv):
    corpus = Path(argv[0]) if argv else Path(score_files()[0]).parents[1]
    files = sorted(p for p in corpus.rglob("*") if p.suffix in (".mxl", ".musicxml", ".xml"))
    read, refused, told, crashes = Counter(), Counter(), Counter(), []
    t0 = time.perf_counter()
    for f in files:
        try:
            perf = load_performance(f)
        except PianoAnimError as e:
            why = str(e).removeprefix(str(f)).strip()
            for kind in ("not a piano part", "percussion"):
                if kind in why:
                    why = f"no piano notes to play (parts {kind})"
            refused[why[:90]] += 1
            continue
        except Exception:  # what this benchmark is here to find
            crashes.append((f, traceback.format_exc().splitlines()[-1]))
            continue
        read["files"] += 1
        read["notes"] += len(perf.notes)
        read[f"hands from the {perf.hand_source}"] += 1
        for n in perf.notices:
            if n.kind in ("ornament", "jump_words"):
                told[n.message.split(":")[0]] += n.count or 1
    seconds = time.perf_counter() - t0
    print(
        f"{len(files)} MusicXML files of {corpus}, read in {seconds:.1f} s ({read['notes'] / seconds:,.0f} notes a second)"
    )
    for what, n in read.items():
        print(f"  {what}: {n:,}")
    print(f"  refused: {sum(refused.values())}")
    for why, n in refused.most_common():
        print(f"    {n:4d}  {why}")
    for what, n in told.most_common():
        print(f"  {what}: {n}")
    print(f"  crashed: {len(crashes)}")
    for f, line in crashes:
        print(f"    {f.relative_to(corpus)}: {line}")
    return 1 if crashes else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
