"""Training pairs from authors' labelled sets: the label mapped back onto the reading the model
writes for the prepared sentence, kept only when the station turns that reading into the label."""
import json
from pathlib import Path

from skyspec.missions import stl
from skyspec.missions.world import load_world
from skyspec.translator import authored
from skyspec.translator.station import prepare

ROOT = Path(__file__).resolve().parents[1]
SAR = ROOT / "missions/examples/sar.world.yaml"
NFZ = "&".join(f"G[0:60](~R_nf{i})" for i in range(1, 6))


def _set(tmp_path, rows):
    path = tmp_path / "set.jsonl"
    path.write_text("".join(json.dumps({"world": str(SAR), **r}) + "\n" for r in rows))
    return path


def test_a_label_becomes_the_reading_over_placeholders(tmp_path):
    sentence = "get over rescue area 2 inside a minute, stay out of every no-fly zone"
    kept, answerable = authored.pairs(_set(tmp_path, [{"sentence": sentence, "stl": f"F[0:60](R_s2)&{NFZ}"}]))
    assert answerable == 1 and len(kept) == 1
    p = prepare(sentence, load_world(SAR))
    (e,) = kept
    assert e.text == p.model_text and "rescue area 2" not in e.text
    atoms = set(stl.atoms(e.formula))
    # a placeholder for the search area and the group phrase as the model reads it: no region id to invent
    (area,) = [a for a in atoms if a in p.lifted.regions]
    assert p.lifted.regions[area].regions == ("R_s2",)
    assert atoms - {area} == {"no-fly zones"}


def test_a_label_the_station_would_not_give_is_dropped(tmp_path):
    rows = [
        # the sentence names no deadline of 30 s
        {"sentence": "get over rescue area 2 inside a minute", "stl": f"F[0:30](R_s2)&{NFZ.replace('60', '30')}"},
        # the sentence never names rescue area 3
        {"sentence": "get over rescue area 2 inside a minute", "stl": f"F[0:60](R_s2)&F[0:60](R_s3)&{NFZ}"},
        # must be refused: not a training pair at all
        {"sentence": "get over the old barn inside a minute", "stl": None},
    ]
    kept, answerable = authored.pairs(_set(tmp_path, rows))
    assert answerable == 2 and kept == []
