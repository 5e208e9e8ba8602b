"""Spoken missions: espeak-ng speaks, sox converts, the real pocketsphinx recognizes, the real
translator reads the transcript. Audio is made here, never downloaded."""
import json
import os
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from skyspec.gcs import speech
from skyspec.gcs.cli import main
from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.world import load_mission, load_world

from locations import EXAMPLES

pytestmark = pytest.mark.skipif(not (shutil.which("espeak-ng") and shutil.which("sox")),
                                reason="espeak-ng and sox make the test audio (make test installs them)")

# The voice and rate pocketsphinx's en-us model reads best of espeak-ng's (docs/benchmarks.md).
SAR = "search rescue area one rescue area two and rescue area three within sixty seconds and avoid all no fly zones"


@pytest.fixture(scope="module", autouse=True)
def cache(tmp_path_factory):
    old = os.environ.get("SKYSPEC_CACHE")
    os.environ["SKYSPEC_CACHE"] = str(tmp_path_factory.mktemp("speech-cache"))
    yield
    if old is None:
        os.environ.pop("SKYSPEC_CACHE")
    else:
        os.environ["SKYSPEC_CACHE"] = old


@pytest.fixture(scope="module")
def sar_wav(tmp_path_factory):
    """The SAR instruction, spoken at espeak's 22.05 kHz and made 44.1 kHz stereo: the recognizer
    must convert it. sox -R: without it sox dithers at random, and the same words heard sure in one
    run were heard unsure in the next ('and' at confidence 0.55-0.61 with en-us+f2)."""
    d = tmp_path_factory.mktemp("audio")
    raw, wav = d / "raw.wav", d / "sar-44k-stereo.wav"
    subprocess.run(["espeak-ng", "-v", "en-us+klatt4", "-s", "175", "-g", "3", "-w", str(raw), SAR], check=True)
    subprocess.run(["sox", "-R", str(raw), "-r", "44100", "-c", "2", str(wav)], check=True)
    return wav


def run_cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_numbers_are_said_and_read_back():
    assert speech.number_words("120") == ["one", "hundred", "twenty"]
    assert speech.number_words("2.5") == ["two", "point", "five"]
    for n in list(range(0, 1000)) + [1000, 1005, 2300, 9999]:
        words = speech.number_words(str(n))
        assert speech._read_number(words + ["seconds"], 0) == (str(n), len(words)), words
    # two numbers said one after the other stay two numbers
    assert speech._read_number("one twenty".split(), 0) == ("1", 1)


def test_region_names_are_said_the_ways_operators_say_them():
    sar, sar3 = load_world(EXAMPLES / "sar.world.yaml"), load_world(EXAMPLES / "sar3.world.yaml")
    def said(w):
        return {(f.region, " ".join(f.words)) for f in speech.region_forms(w)}
    assert {("R_nf1", "no fly zone one"), ("R_nf1", "r n f one"), ("R_s2", "area two"),
            ("H", "launch point")} <= said(sar)
    assert {("NFZ3", "n f z three"), ("NFZ3", "no fly zone three"), ("T2", "t two"), ("T2", "target two")} <= said(sar3)
    tokens = [f.token for f in speech.region_forms(sar) + speech.region_forms(sar3)]
    assert all(" " not in t for t in tokens)


def test_every_word_of_the_language_can_be_said(tmp_path):
    """Nothing is silently dropped: each word of the model has a pronunciation in the dictionary the
    decoder loads (a word the dictionary lacks is spelled)."""
    r = speech.Recognizer(load_world(EXAMPLES / "sar3.world.yaml"), "lm", cache=tmp_path)
    dictionary = {line.split()[0].split("(")[0] for line in (r.folder / "words.dict").read_text().splitlines()}
    lm = (r.folder / "mission.lm").read_text()
    unigrams = lm.split("\\1-grams:")[1].split("\\2-grams:")[0].split("\n")
    words = {line.split()[1] for line in unigrams if len(line.split()) >= 2} - {"<s>", "</s>"}
    assert words and words <= dictionary
    assert "uav" in r.spelled and speech.pronounce("uav").phones == ("Y UW EY V IY",)
    # ... and said as espeak-ng's letter-to-sound rules say it ("you-av"), a second pronunciation
    assert {"uav Y UW EY V IY", "uav(2) Y UW AE V"} <= set((r.folder / "words.dict").read_text().splitlines())
    assert speech.pronounce("loitered").how == "compound"


def test_model_is_rebuilt_when_the_world_changes_and_reused_when_not(tmp_path):
    world = load_world(EXAMPLES / "sar.world.yaml")
    first = speech.Recognizer(world, "lm", cache=tmp_path)
    stamp = (first.folder / "done").stat().st_mtime_ns
    again = speech.Recognizer(world, "lm", cache=tmp_path)
    assert again.folder == first.folder and (again.folder / "done").stat().st_mtime_ns == stamp
    r = world.regions[0]
    changed = replace(world, regions=(replace(r, aliases=(*r.aliases, "casualty site")), *world.regions[1:]))
    rebuilt = speech.Recognizer(changed, "lm", cache=tmp_path)
    assert rebuilt.folder != first.folder
    assert "casualty_site" in (rebuilt.folder / "words.dict").read_text()


def test_spoken_sar_instruction_translates_to_the_sar_stl(capsys, sar_wav):
    code, out = run_cli(capsys, "translate", "--audio", str(sar_wav), "--world", str(EXAMPLES / "sar.world.yaml"),
                        "--json")
    assert code == 0, out
    expected = stl.to_dataset(stl.canonical(stl.parse(load_mission(EXAMPLES / "sar.mission.yaml").stl)))
    assert out["canonical"] == expected
    heard = out["speech"]
    assert "rescue area 1" in heard["transcript"] and "60 seconds" in heard["transcript"]
    regions = [w for w in heard["words"] if w["region"]]
    assert [w["region"] for w in regions] == ["R_s1", "R_s2", "R_s3"]
    assert all(0 <= w["confidence"] <= 1 and w["start_s"] < w["end_s"] for w in heard["words"])


@pytest.mark.parametrize("kind", ["silent", "not audio", "empty"])
def test_unusable_recordings_are_refused_with_the_reason(capsys, tmp_path, kind):
    import soundfile
    path = tmp_path / "mission.wav"
    if kind == "silent":
        soundfile.write(str(path), np.zeros(16000 * 2, dtype=np.float32), 16000)
    elif kind == "not audio":
        path.write_text("search rescue area 1 within 60 seconds\n")
    else:
        soundfile.write(str(path), np.zeros(0, dtype=np.float32), 16000)
    code, out = run_cli(capsys, "translate", "--audio", str(path), "--world", str(EXAMPLES / "sar.world.yaml"),
                        "--json")
    assert code == 2
    assert out["where"] == str(path)
    assert {"silent": "is silent", "not audio": "cannot read", "empty": "no samples"}[kind] in out["error"]


def test_a_region_name_heard_unsure_is_asked_back_not_guessed():
    words = (speech.Word("search", 0.9, 0.0, 0.4), speech.Word("rescue area 2", 0.31, 0.4, 1.2, region="R_s2"),
             speech.Word("60", 0.95, 1.3, 1.7, number=True))
    t = speech.Transcript("search rescue area 2 within 60 seconds", words, 2.0, 0.2, "lm")
    with pytest.raises(InputError) as e:
        speech.ask_back(t, "mission.wav")
    assert "'rescue area 2'" in e.value.message and e.value.where == "mission.wav"
    sure = speech.Transcript(t.text, (words[0], words[2]), 2.0, 0.2, "lm")
    speech.ask_back(sure, "mission.wav")                    # a sure transcript is no question
    unsure_word = speech.Transcript(t.text, (speech.Word("search", 0.2, 0, 0.4),), 2.0, 0.2, "lm")
    speech.ask_back(unsure_word, "mission.wav")             # marked for the operator, not asked ...
    choice = speech.Transcript(t.text, (speech.Word("or", 0.02, 0, 0.4),), 2.0, 0.2, "lm")
    with pytest.raises(InputError, match="'or'"):
        speech.ask_back(choice, "mission.wav")              # an 'or' heard in a pause is asked
    with pytest.raises(InputError, match="'search'"):
        speech.ask_back(unsure_word, "mission.wav", strict=True)   # ... unless nobody reads it before it flies


def test_a_region_the_other_readings_hear_is_asked_back_even_when_no_word_is_unsure():
    """The best reading lost T2 among small words ('the to'), each heard with a fine posterior; a
    next reading of the recording has T2 there: asked, not flown as a mission without T2."""
    world = load_world(EXAMPLES / "sar3.world.yaml")
    r = speech.Recognizer(world, "lm")

    def said(text):
        return [(w, 0, 0, 0.9) for w in text.split()]

    best, _ = r._written(said("give me a pass over the to and t_three in less than four minutes"))
    other, _ = r._written(said("give me a pass over t_two and t_three in less than four minutes"))
    assert speech._doubt(best, other) == speech.Doubt("", "T2", 0.0)
    swapped, _ = r._written(said("give me a pass over t_two and t_one in less than four minutes"))
    assert speech._doubt(other, swapped) == speech.Doubt("T3", "T1", 0.0)
    small_words, _ = r._written(said("so give me the pass over t_two and t_three in less than four minutes"))
    assert speech._doubt(other, small_words) is None
    # with no other reading at all, 'the to' sounds like "t two" (one phone apart): asked as well
    assert speech._sounds_like_region(best, speech.region_forms(world)) == speech.Doubt("the to", "T2", 0.0)
    assert speech._sounds_like_region(other, speech.region_forms(world)) is None
    t = speech.Transcript("give me a pass over the to and T3 in less than 4 minutes", tuple(best), 3.0, 0.1, "lm",
                          doubt=speech.Doubt("the to", "T2", 1.2))
    assert not t.questions
    with pytest.raises(InputError, match="heard 'the to' there, but it may be 'T2'") as e:
        speech.ask_back(t, "mission.wav")
    assert e.value.where == "mission.wav"


def test_push_to_talk_fed_with_a_recording(qtbot, sar_wav):
    from PySide6.QtCore import Qt

    from skyspec.gcs.push_to_talk import PushToTalk
    w = PushToTalk(load_world(EXAMPLES / "sar.world.yaml"))
    qtbot.addWidget(w)
    w.use_file(sar_wav)
    assert w.button.isEnabled()
    qtbot.keyPress(w, Qt.Key_Space)
    assert w.status.text() == "listening..."
    with qtbot.waitSignal(w.heard, timeout=300_000) as got:
        qtbot.keyRelease(w, Qt.Key_Space)
    text, uncertain = got.args
    assert text.startswith("search rescue area 1, rescue area 2 and rescue area 3 within 60 seconds")
    assert uncertain == [x.text for x in w.last.uncertain]
    assert w.peak_dbfs > -30                         # espeak-ng speaks well above -30 dBFS
    assert w.status.text().startswith("heard: ")


def test_push_to_talk_without_a_microphone_says_why(qtbot):
    from skyspec.gcs.push_to_talk import PushToTalk
    w = PushToTalk(load_world(EXAMPLES / "sar.world.yaml"), device="no such microphone")
    qtbot.addWidget(w)
    assert not w.button.isEnabled()
    assert w.button.toolTip().startswith("no microphone: ") and w.status.text() == w.button.toolTip()


def test_push_to_talk_refuses_a_silent_recording(qtbot, tmp_path):
    import soundfile

    from skyspec.gcs.push_to_talk import PushToTalk
    w = PushToTalk(load_world(EXAMPLES / "sar.world.yaml"))
    qtbot.addWidget(w)
    soundfile.write(str(tmp_path / "quiet.wav"), np.zeros(8000, dtype=np.float32), 16000)
    with pytest.raises(InputError, match="silent"):
        w.use_file(tmp_path / "quiet.wav")


def test_fly_takes_the_spoken_instruction(sar_wav, tmp_path, capsys):
    """`fly --audio`: the transcript is the instruction the pipeline translates (not flown here)."""
    from skyspec.gcs.cli import build_parser
    from skyspec.gcs.cli.fly import request
    args = build_parser().parse_args(["fly", "--audio", str(sar_wav), "--world", str(EXAMPLES / "sar.world.yaml")])
    req, heard = request(args)
    assert req.instruction == heard.text and heard.text.startswith("search rescue area 1, rescue area 2 and")
    assert req.stl is None and not heard.uncertain      # nothing unsure: flown without review, so it must be
    silent = tmp_path / "silent.wav"
    import soundfile
    soundfile.write(str(silent), np.zeros(16000, dtype=np.float32), 16000)
    assert main(["fly", "--audio", str(silent), "--world", str(EXAMPLES / "sar.world.yaml"), "--json"]) == 2
    assert "is silent" in json.loads(capsys.readouterr().out)["error"]


def test_space_held_in_the_station_window_talks_but_not_while_typing(qtbot, sar_wav):
    from PySide6.QtCore import Qt
    from PySide6.QtWidgets import QLineEdit, QVBoxLayout, QWidget

    from skyspec.gcs.push_to_talk import PushToTalk
    host = QWidget()
    qtbot.addWidget(host)
    box, ptt = QLineEdit(host), PushToTalk(load_world(EXAMPLES / "sar.world.yaml"), host)
    layout = QVBoxLayout(host)
    layout.addWidget(box)
    layout.addWidget(ptt)
    ptt.bind_space(host)
    ptt.use_file(sar_wav)
    qtbot.keyClick(box, Qt.Key_Space)
    assert box.text() == " " and ptt.status.text() == ""          # typed, not talked
    qtbot.keyPress(host, Qt.Key_Space)
    assert ptt.status.text() == "listening..."
    with qtbot.waitSignal(ptt.heard, timeout=300_000):
        qtbot.keyRelease(host, Qt.Key_Space)


def test_the_class_model_written_out_gives_each_region_its_share_of_the_class(tmp_path):
    """pocketsphinx reads both models: a region word inside the expanded n-gram has the class's
    probability times the word's share of the class, and the words after it see the class's context."""
    from pocketsphinx import NGramModel
    corpus = [["go", "to", "cls", "then", "cls"], ["go", "to", "cls", "and", "cls"], ["reach", "cls"], ["now", "go"]]
    (tmp_path / "class.lm").write_text(speech._arpa(corpus))
    (tmp_path / "words.lm").write_text(speech._expanded(speech._arpa(corpus), "cls", {"t_two": 0.25, "area_one": 0.75}))
    cls, words = NGramModel.readfile(str(tmp_path / "class.lm")), NGramModel.readfile(str(tmp_path / "words.lm"))

    def log10p(model, *ngram):            # pocketsphinx takes the word first, then its history backwards
        return model.prob(list(ngram[::-1])) * np.log10(1.0001)
    for share, member in ((0.25, "t_two"), (0.75, "area_one")):
        for ngram in (["go", "to", "cls"], ["cls", "then", "cls"], ["reach", "cls"], ["now", "cls"]):
            expanded = [member if w == "cls" else w for w in ngram]
            assert log10p(words, *expanded) == pytest.approx(log10p(cls, *ngram) + np.log10(share), abs=2e-3)
        assert log10p(words, "to", member, "then") == pytest.approx(log10p(cls, "to", "cls", "then"), abs=2e-3)


def test_a_list_heard_as_a_sequence_in_another_reading_is_asked_back():
    """'area 2 and area 3' (a list) and 'area 2 then area 3' (a sequence) fly different missions:
    where the next readings join two visits otherwise, or the joining word is unsure, it is asked."""
    r = speech.Recognizer(load_world(EXAMPLES / "sar.world.yaml"), "lm")

    def heard(text, confidence=0.9):
        return speech._marked_joins(r._written([(w, 0, 0, confidence) for w in text.split()])[0])
    best = heard("check out area_two then search area_three before three hundred seconds")
    other = heard("check out area_two and search area_three before three hundred seconds")
    assert [w.text for w in best if w.joins] == ["then"]
    assert speech._join_doubt(best, other) == speech.Doubt("then", "and", 0.0)
    assert speech._join_doubt(best, heard("so check out area_two then search area_three within 300 seconds")) is None
    assert speech._join_doubt(best, heard("check out area_one and search area_three")) is None  # a region doubt
    t = speech.Transcript("check out area 2 then search area 3", tuple(best), 3.0, 0.1, "lm",
                          doubt=speech._join_doubt(best, other))
    with pytest.raises(InputError, match="heard 'then' there, but it may be 'and'"):
        speech.ask_back(t, "mission.wav")
    unsure = heard("check out area_two then search area_three", confidence=0.4)
    assert [w.text for w in speech.Transcript("", tuple(unsure), 3.0, 0.1, "lm").questions] == \
        ["area 2", "then", "area 3"]
    assert not [w for w in heard("then search area_three", confidence=0.4) if w.joins]   # joins no two visits


ENROLL_TOOLS = all(shutil.which(t) for t in ("sphinx_fe", "pocketsphinx_mdef_convert")) \
    and os.path.exists("/usr/lib/sphinxtrain/bw")


def test_the_shipped_mixture_weights_read_back_are_distributions():
    """The wheel's quantized weights (sendump) read back: per senone and stream, weights that sum to one
    (less what 8-bit quantization drops), for every senone of the model definition."""
    from pocketsphinx import get_model_path

    from skyspec.gcs import speech_enroll
    w = speech_enroll.read_sendump(Path(get_model_path("en-us/en-us")) / "sendump")
    assert w.shape == (5126, 3, 128)
    sums = w.sum(axis=2)
    assert 0.85 < sums.min() and sums.max() < 1.01


@pytest.mark.slow
@pytest.mark.skipif(not ENROLL_TOOLS, reason="enrollment needs sphinxtrain, sphinxbase-utils, pocketsphinx "
                                             "(make test installs them)")
def test_enrollment_writes_a_transform_the_spoken_missions_then_use(capsys, tmp_path, sar_wav):
    world = str(EXAMPLES / "sar.world.yaml")
    code, out = run_cli(capsys, "speech", "prompts", "--world", world, "--json")
    assert code == 0 and len(out["prompts"]) == 20
    code, refused = run_cli(capsys, "speech", "enroll", "--recordings", str(tmp_path), "--json")
    assert code == 2 and "p00.wav" in refused["error"]
    from skyspec.gcs.speech_bench import synthesize
    for p in out["prompts"]:      # as the benchmark speaks (16 kHz by sox): bw aligns each of them
        synthesize(p["text"], tmp_path / p["file"], "en-us+klatt4", 175)
    code, enrolled = run_cli(capsys, "speech", "enroll", "--recordings", str(tmp_path), "--world", world, "--json")
    assert code == 0, enrolled
    assert Path(enrolled["transform"]) == speech.enrolled_path()
    lines = speech.enrolled_path().read_text().split("\n")
    assert lines[:3] == ["1", "3", "13"]         # one class, three streams of 13: MLLR's A and b per stream
    try:
        assert speech.recognizer(load_world(world))._decoder.config["mllr"] == enrolled["transform"]
        code, heard = run_cli(capsys, "translate", "--audio", str(sar_wav), "--world", world, "--json")
        expected = stl.to_dataset(stl.canonical(stl.parse(load_mission(EXAMPLES / "sar.mission.yaml").stl)))
        assert code == 0 and heard["canonical"] == expected
    finally:
        speech.enrolled_path().unlink()      # the other tests hear with the shipped model


def test_enrollment_prompts_are_never_the_benchmarks_sentences():
    """An operator (and the benchmark's enrolled row) adapts on sentences the benchmark never says: no prompt is a
    benchmark mission as said, nor holds one of its clauses of five words or more."""
    from skyspec.gcs import speech_bench, speech_enroll
    world = load_world(EXAMPLES / "sar.world.yaml")
    said = [p.text for p in speech_enroll.prompts(world)]
    assert len(set(said)) == len(said) == speech_enroll.PROMPTS
    clauses = set()
    for m in speech_bench.missions(speech_bench.BENCHMARK_N):
        text = speech_bench.script(m.sentence, m.world)[0]
        clauses |= {c.strip() for c in text.split(".") if len(c.split()) >= 5}
        assert text.replace(".", "") not in said, m.sentence
    assert not [(c, p) for c in clauses for p in said if f" {c} " in f" {p} "]


def test_a_recording_bw_could_not_count_is_found_in_its_log():
    """bw (SphinxTrain 1.0.8) skips an utterance it cannot transcribe or align and still exits 0: these are its
    lines for one counted, one with a word it could not look up, one whose recording was another prompt's."""
    from skyspec.gcs import speech_enroll
    log = "\n".join([
        "utt>     1                       p01 1114    0   504 26  10 9 2.796657e-102 -1.706928e+02 -1.901518e+05 "
        "utt 0.036x 3.157e upd 0.036x 3.160e fwd 0.014x 3.074e bwd 0.022x 3.220e gau 0.093x 3.332e",
        "utt>     3                       p03  950    0   348 utt 0.000x 0.999e upd 0.000x 0.968e fwd 0.000x 0.000e",
        'ERROR: "baum_welch.c", line 324: p04 ignored',
        "utt>     4                       p04  321    0   380 69  utt 0.027x 3.708e upd 0.026x 3.681e fwd 0.026x",
        "overall> stats 19207 (-0) -1.590451e+02 -3.054779e+06 0.033x 3.516e"])
    assert speech_enroll.unaligned(log) == ["p03", "p04"]


def test_word_errors_are_counted_by_the_kind_of_word_said():
    from skyspec.gcs import speech_bench
    world = load_world(EXAMPLES / "sar.world.yaml")
    sentence = "search R_s1 and then R_s2 within 60 seconds"
    said = speech_bench.script(sentence, world)[1]
    kinds = speech_bench.word_kinds(sentence, world)
    assert list(zip(said, kinds)) == [("search", "other"), ("r", "region"), ("s", "region"), ("one", "region"),
                                      ("and", "join"), ("then", "join"), ("r", "region"), ("s", "region"),
                                      ("two", "region"), ("within", "other"), ("sixty", "number"),
                                      ("seconds", "other")]
    heard = "search are s one and r s two within sixty six seconds".split()
    e = speech_bench.word_errors([(said, kinds, heard), (said, kinds, [])])
    assert e["kinds"]["region"] == {"said": 12, "substituted": 1, "deleted": 6}
    assert e["kinds"]["join"] == {"said": 4, "deleted": 3}
    assert e["kinds"]["number"] == {"said": 2, "deleted": 1}
    assert e["inserted"] == 1 and (("r", "are"), 1) in e["confusions"] and (("", "six"), 1) in e["confusions"]
