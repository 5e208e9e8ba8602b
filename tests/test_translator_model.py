"""The shipped model through the station's interface and the CLI (loaded once per session)."""
import json
from pathlib import Path

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError, UnknownRegionError
from skyspec.missions.world import load_world
from skyspec.translator.station import Misreading

ROOT = Path(__file__).resolve().parents[1]
SAR = str(ROOT / "missions/examples/sar.world.yaml")
CAMPUS = str(ROOT / "translator/data/worlds/campus.world.yaml")
pytestmark = pytest.mark.skipif(not (ROOT / "translator/model/model.safetensors").exists(), reason="no shipped model")


@pytest.fixture(scope="session")
def translate():
    from skyspec import translator
    translator.get_model()          # load once
    return translator.translate


@pytest.fixture(scope="session")
def sar():
    return load_world(SAR)


def test_shipped_model_is_small_and_documented():
    folder = ROOT / "translator/model"
    assert (folder / "model.safetensors").stat().st_size <= 20 * 1024 * 1024
    card = (folder / "README.md").read_text()
    assert "CC BY 4.0" in card and "UAV-NL2STL" in card and "SANIS-HITSZ" in card
    assert not list(folder.glob("*.bin")) and not list(folder.glob("*.pt"))   # safetensors only


def test_held_out_rows(translate):
    from skyspec.translator.data import load_dataset, splits
    rows = splits(load_dataset())["test"][::6]
    hits = 0
    for p in rows:
        try:
            hits += stl.canonical(translate(p.sentence).formula) == stl.canonical(p.formula)
        except InputError:
            pass   # an explicit refusal counts as a miss
    assert hits >= 0.9 * len(rows)


def test_translation_fields_and_spans(translate):
    text = "The UAV must avoid the zorblax pylon and reach the quide mast within 45 timesteps."
    t = translate(text)
    assert stl.parse(t.stl) is not None and t.paper and t.canonical
    assert t.think
    for a in t.atoms:
        assert text[a.start:a.end] == a.name
    assert t.timings_ms["total"] > 0


def test_world_grounding_and_enforced_safety(translate, sar):
    t = translate("Search rescue area 1 and R_s2 within 60 seconds.", world=sar)
    assert set(stl.atoms(t.formula)) >= {"R_s1", "R_s2"}
    assert sorted(t.added_safety) == sorted(f"G[0:60](~R_nf{i})" for i in range(1, 6))
    assert t.spec is not None and t.spec.world is sar
    t2 = translate("Search rescue area 1 within 60 seconds and avoid all no-fly zones.", world=sar)
    assert t2.added_safety == ()
    assert {f"R_nf{i}" for i in range(1, 6)} <= set(stl.atoms(t2.formula))


def test_unknown_region_is_an_error_with_close_matches(translate, sar):
    with pytest.raises(UnknownRegionError) as e:
        translate("Fly to rescue area 9 within 60 seconds.", world=sar)
    assert e.value.exit_code == 2 and e.value.candidates


def test_a_region_the_world_lacks_is_an_error_whatever_the_model_does_with_it(translate, sar):
    with pytest.raises(UnknownRegionError):
        translate("Reach rescue area 1 within 60 seconds, then return to the bakery by 90 seconds.", world=sar)


def test_minutes_and_dt(translate):
    campus = load_world(CAMPUS)   # dt = 0.5 s
    t = translate("Reach the water tank within 1 minute.", world=campus)
    assert "F[0:120](water tank)" in t.stl


def test_generate_interface():
    from skyspec import translator
    out = translator.generate("Reach the tower within 10 steps", max_new_tokens=8)
    assert isinstance(out, str)


def _cli(capsys, *argv):
    from skyspec.gcs.cli import main
    code = main(list(argv))
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1            # exactly one JSON object on stdout
    return code, json.loads(out[0])


def test_cli_translate_json(capsys, translate):
    code, obj = _cli(capsys, "translate", "Reach R_s3 within 40 s and avoid no-fly zone 2.", "--world", SAR, "--json")
    assert code == 0
    assert {"stl", "paper", "canonical", "think", "atoms", "added_safety", "latency_ms", "unused_words",
            "reread"} <= set(obj)
    assert "R_s3" in obj["stl"] and len(obj["added_safety"]) == 4
    assert obj["reread"] is None and obj["timings_ms"]["samples"] == 0     # the greedy reading passed every check


@pytest.mark.parametrize("text", ["", "   ", "x" * 10_000, "what's the weather?", "Vuela a la zona dos en un minuto",
                                  "Reach the tower within 50 seconds and never enter the tower."])
def test_cli_bad_input_exit_2(capsys, translate, text):
    code, obj = _cli(capsys, "translate", text, "--json")
    assert code == 2 and obj["error"]


def test_cli_unknown_region_exit_2(capsys, translate):
    code, obj = _cli(capsys, "translate", "Reach the helipad within 30 s.", "--world", SAR, "--json")
    assert code == 2 and "helipad" in obj["error"]


def test_cli_eval(capsys, tmp_path, translate):
    from skyspec.translator.data import load_dataset, splits
    rows = splits(load_dataset())["test"][:4]
    f = tmp_path / "few.jsonl"
    f.write_text("".join(json.dumps({"sentence": p.sentence, "stl": stl.to_dataset(p.formula)}) + "\n" for p in rows))
    code, obj = _cli(capsys, "translate", "eval", str(f), "--json")
    assert code == 0 and obj["n"] == 4 and 0 <= obj["exact_match"] <= 1 and obj["syntax_valid"] == 1.0
    assert {"per_family", "latency_ms_p50", "latency_ms_p95"} <= set(obj)
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"sentence": "x"}\n')
    code, obj = _cli(capsys, "translate", "eval", str(bad), "--json")
    assert code == 2 and "bad.jsonl:1" in obj["where"]


def test_cli_eval_scores_sentences_that_must_be_refused(capsys, tmp_path, translate):
    # "stl": null: a refusal is the right answer, and a mission produced for it is counted silently wrong
    rows = [{"sentence": "Reach the helipad within 30 s.", "stl": None, "world": SAR},
            {"sentence": "Search area 1 within 60 seconds.", "stl": None, "world": SAR}]
    f = tmp_path / "refuse.jsonl"
    f.write_text("".join(json.dumps(r) + "\n" for r in rows))
    code, obj = _cli(capsys, "translate", "eval", str(f), "--json")
    assert code == 0 and obj["must_refuse"] == 2 and obj["refused_answerable"] == 0
    assert obj["exact_match"] == 0.5 and obj["silent_wrong"] == 1
    assert obj["misreadings"][0]["line"] == 2 and obj["misreadings"][0]["expected"] is None
    assert obj["must_refuse_refused"] == 1 and obj["answerable"] == 0 and obj["silent_wrong_answerable"] == 0
    # counts only: nothing of the file's sentences comes back (a set scored unseen stays unseen)
    code, obj = _cli(capsys, "translate", "eval", str(f), "--json", "--counts")
    assert code == 0 and obj["must_refuse_refused"] == 1 and "Search area" not in json.dumps(obj)


def test_hold_arithmetic_is_computed_in_the_trace(translate):
    t = translate("Loiter over the tower for 10 timesteps within 90 timesteps.")
    assert "90 - 10 = 80" in t.think
    assert stl.canonical(t.formula) == stl.canonical(stl.parse("F[0:80](G[0:10](tower))"))


@pytest.mark.parametrize("text", ["Avoid the pond and loiter over the tower for 10 timesteps within 90 timesteps.",
                                  "Avoid the rock and reach the gate within 20 timesteps.",
                                  "Reach the gate within 20 timesteps and then fly to the shed by 40 timesteps."])
def test_a_region_is_never_passed_over_in_silence(translate, text):
    # (the shipped model drops the pond and the rock from the first two: the station must say so)
    try:
        t = translate(text)
    except InputError as e:
        # refused, never silent
        assert "leaves out" in str(e) or "contradictory" in str(e) or isinstance(e, Misreading)
        return
    for region in ("pond", "tower", "rock", "gate", "shed"):
        assert region not in text or region in stl.atoms(t.formula), region


@pytest.mark.parametrize("text, limit", [
    ("Reach the gate within 20 seconds and stay below 400 ft.", "G[0:20](z <= 121)"),
    ("Reach the gate within 20 seconds, at most 10 knots.", "G[0:20](vx <= 5)"),
    ("Reach the gate within 20 seconds and stay above 12.5 m.", "G[0:20](z >= 13)")])
def test_a_height_or_speed_is_never_passed_over_in_silence_nor_loosened(translate, text, limit):
    try:
        t = translate(text)
    except InputError as e:     # an explicit refusal that names the limit
        assert "leaves out" in str(e) or "does not read" in str(e)
        return
    assert limit in t.stl and "400" not in t.stl, t.stl


def test_the_papers_search_and_rescue_mission(translate):
    from skyspec.missions.world import load_mission
    m = load_mission(ROOT / "missions/examples/sar.mission.yaml")
    t = translate(m.instruction, world=m.world)
    assert stl.canonical(t.formula) == stl.canonical(stl.parse(m.stl))


@pytest.mark.parametrize("text,want", [
    # a limit the first reading turned round or dropped: read apart and kept for the whole mission
    ("Police request: get the drone onto the library roof inside a minute, flying above 30 m.",
     "F[0:120](library roof)&G[0:120](z >= 30)"),
    # a hold done by a deadline, then home by a later one: the later part starts at the first's deadline
    ("Orbit over the library roof for 10 s, wrapping up by 50 s, and then have the drone back at the helipad by 80 s.",
     "F[0:80](G[0:20](library roof))&F[100:160](helipad)"),
    # minutes and seconds, one duration
    ("get over the water tank, you've got one minute thirty", "F[0:180](water tank)"),
])
def test_operators_words_the_first_reading_misses(translate, text, want):
    campus = load_world(CAMPUS)
    t = translate(text, world=campus)
    enforced = " & ".join(f"G[0:{stl.horizon(stl.parse(want)):g}](~{z})" for z in ("NFZ1", "NFZ2", "crane"))
    assert stl.canonical(t.formula) == stl.canonical(stl.parse(f"{want}&{enforced}")), (t.stl, t.reread)


def test_a_wait_said_as_do_not_enter_until_is_one_wait(translate, sar):
    t = translate("don't go into area 2 until you have checked in at area 3, and be in area 2 within 110 s", world=sar)
    assert stl.canonical(t.formula) == stl.canonical(stl.parse(
        "(~R_s2)U[0:110](R_s3)&F[0:110](R_s2)&" + "&".join(f"G[0:110](~R_nf{i})" for i in range(1, 6))))


@pytest.mark.parametrize("text, want", [
    # a choice of three said as one list: the first reading leaves one out, the list read as one offers each
    ("Pick one: R_s1, R_s2 or R_s3. Be there within two and a half minutes.",
     "F[0:150](R_s1)|F[0:150](R_s2)|F[0:150](R_s3)"),
    # two parts with times of their own offered as a choice
    ("R_s1 within 80 s or, failing that, search area 3 within 100 s", "F[0:80](R_s1)|F[0:100](R_s3)"),
    # a region to skip is no part of the mission
    ("Skip R_s2 this time; cover R_s1 and R_s3 in 100 s.", "F[0:100](R_s1)&F[0:100](R_s3)"),
])
def test_lists_and_skips_as_operators_say_them(translate, sar, text, want):
    t = translate(text, world=sar)
    h = stl.horizon(stl.parse(want))
    enforced = "&".join(f"G[0:{h:g}](~R_nf{i})" for i in range(1, 6))
    assert stl.canonical(t.formula) == stl.canonical(stl.parse(f"({want})&{enforced}")), (t.stl, t.reread)



def test_a_corridor_said_for_the_whole_time_is_kept_while_each_part_is_read_on_its_own(translate):
    bridge = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/hallam_bridge.world.yaml")
    t = translate("Downstream lane the whole time: hover over the fender wall for 15 s, done by 60 s, then home to "
                  "the compound by 150 s", world=bridge)
    assert {"G[0:150](downstream_lane)", "F[60:150](south_bank_compound)"} <= set(t.stl.replace(" ", "").split("&")), \
        (t.stl, t.reread)
