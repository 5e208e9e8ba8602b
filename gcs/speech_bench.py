"""Spoken-mission benchmark: espeak-ng speaks held-out missions over the example worlds, sox makes
them 16 kHz mono (and noisy at 20 dB SNR for half), and each recognizer transcribes them.

    python -m skyspec.gcs.speech_bench [--n 64] [--out docs/benchmarks.md]

Figures: word error rate (jiwer), region names heard right, the share of missions whose spoken
translation equals the typed one (asked back / silently different counted apart), real-time factor;
the mission-biased model and pocketsphinx's generic English model side by side (and, with
``--grammar``, the JSGF grammar: slow)."""
from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from skyspec.missions.errors import InputError
from skyspec.missions.world import World, load_mission, load_world

from . import speech

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "missions" / "examples"
# espeak-ng voices and speaking rates (words per minute). Its male voices are read far worse by the
# en-us acoustic model (about 50% WER on a trial of six missions against 10-30% for these).
VOICES = ("en-us+f2", "en-us+klatt4")
RATES = (150, 175)
SNR_DB = 20.0
WORD_GAP = 3                  # espeak-ng's pause between words, 10 ms units
BENCHMARK_N = 64              # missions in the benchmark; tuning missions are never among them


@dataclass(frozen=True)
class Mission:
    """One benchmark mission: the sentence said, its world and the world's name."""
    sentence: str
    world: World
    world_name: str


def missions(n: int, tuning: bool = False) -> list[Mission]:
    """The example missions' own instructions, then held-out test sentences over the example worlds;
    ``tuning``: other test sentences (from the end of the file), never those of the benchmark."""
    out = []
    for p in sorted(EXAMPLES.glob("*.mission.yaml")) if not tuning else ():
        m = load_mission(p)
        if m.instruction:
            out.append(Mission(" ".join(m.instruction.split()), m.world, p.name))
    rows = [json.loads(line) for line in (speech._DATA / "freeform_test.jsonl").read_text().splitlines()]
    by_world: dict[str, list[str]] = {}
    for r in rows:
        if "missions/examples" in (r.get("world") or ""):
            by_world.setdefault(Path(r["world"]).name, []).append(r["sentence"])
    if tuning:      # from the other end, never a sentence of the benchmark
        bench = {m.sentence for m in missions(BENCHMARK_N)}
        by_world = {k: [s for s in v[::-1] if s not in bench] for k, v in by_world.items()}
    names = sorted(by_world)
    worlds: dict[str, World] = {}        # each world read once: its missions share it
    i = 0
    while len(out) < n and any(by_world.values()):
        name = names[i % len(names)]
        if by_world[name]:
            if name not in worlds:
                worlds[name] = load_world(EXAMPLES / name)
            out.append(Mission(by_world[name].pop(0), worlds[name], name))
        i += 1
    return out[:n]


def script(sentence: str, world: World) -> tuple[str, list[str], list[str]]:
    """(what the voice says, the reference words, the regions named in order)."""
    forms = {f.token: f for f in speech.region_forms(world)}
    clauses = speech._clauses(sentence, speech._speaker(world))
    said = lambda c: [w for t in c for w in (forms[t].words if t in forms else [t])]
    text = ". ".join(" ".join(said(c)) for c in clauses)
    regions = [forms[t].region for c in clauses for t in c if t in forms]
    return text, [w for c in clauses for w in said(c)], regions


WordKind = Literal["region", "number", "join", "other"]
KINDS: tuple[WordKind, ...] = ("region", "number", "join", "other")


def word_kinds(sentence: str, world: World) -> list[WordKind]:
    """What each reference word of ``script`` is: a word of a region's name, a number word, a word that joins two
    visits (and, or, then...), or any other."""
    forms = {f.token: f for f in speech.region_forms(world)}
    out: list[WordKind] = []
    for t in (t for c in speech._clauses(sentence, speech._speaker(world)) for t in c):
        out += ["region"] * len(forms[t].words) if t in forms else \
            ["number" if t in speech._NUMBER_WORDS else "join" if t in speech.JOINS else "other"]
    return out


def word_errors(said: list[tuple[list[str], list[WordKind], list[str]]]) -> dict:
    """Over (reference words, their kinds, words heard): per kind, how many were said and how many substituted or
    deleted; words inserted; and the most frequent confusions (said -> heard, "" for none)."""
    import jiwer
    per = {k: Counter() for k in KINDS}
    confusions: Counter = Counter()
    inserted = 0
    for ref, kinds, hyp in said:
        for k in kinds:
            per[k]["said"] += 1
        if not hyp:
            for w, k in zip(ref, kinds):
                per[k]["deleted"] += 1
                confusions[(w, "")] += 1
            continue
        for chunk in jiwer.process_words(" ".join(ref), " ".join(hyp)).alignments[0]:
            r, h = ref[chunk.ref_start_idx:chunk.ref_end_idx], hyp[chunk.hyp_start_idx:chunk.hyp_end_idx]
            if chunk.type == "insert":
                inserted += len(h)
                confusions[("", " ".join(h))] += 1
            elif chunk.type in ("substitute", "delete"):
                for w, k in zip(r, kinds[chunk.ref_start_idx:chunk.ref_end_idx]):
                    per[k]["substituted" if chunk.type == "substitute" else "deleted"] += 1
                confusions[(" ".join(r), " ".join(h))] += 1
    return {"kinds": {k: dict(c) for k, c in per.items()}, "inserted": inserted,
            "confusions": confusions.most_common(15)}


def synthesize(text: str, out: Path, voice: str, rate: int, snr_db: float | None = None, seed: int = 0) -> float | None:
    """espeak-ng -> sox 16 kHz mono 16-bit; with ``snr_db`` white noise mixed in at that SNR (returned)."""
    with tempfile.TemporaryDirectory() as tmp:
        raw, clean = Path(tmp) / "raw.wav", Path(tmp) / "clean.wav"
        subprocess.run(["espeak-ng", "-v", voice, "-s", str(rate), "-g", str(WORD_GAP), "-w", str(raw), text],
                       check=True, capture_output=True)
        subprocess.run(["sox", "-R", str(raw), "-r", "16000", "-c", "1", "-b", "16", str(clean)], check=True,
                       capture_output=True)
        if snr_db is None:
            shutil.copy(clean, out)
            return None
        speech_rms = _rms(clean)
        noise = Path(tmp) / "noise.wav"
        # sox's white noise at full scale is uniform on [-1, 1]: RMS 1/sqrt(3)
        gain = speech_rms / 10 ** (snr_db / 20) * np.sqrt(3)
        seconds = subprocess.run(["soxi", "-D", str(clean)], check=True, capture_output=True, text=True).stdout.strip()
        subprocess.run(["sox", "-R", "-r", "16000", "-c", "1", "-b", "16", "-n", str(noise), "synth", seconds,
                        "whitenoise", "vol", f"{gain:.6f}"], check=True, capture_output=True)
        subprocess.run(["sox", "-R", "-m", "-v", "1", str(clean), "-v", "1", str(noise), str(out)], check=True,
                       capture_output=True)
        return 20 * np.log10(speech_rms / _rms(noise))


def _rms(path: Path) -> float:
    import soundfile
    x, _ = soundfile.read(str(path), dtype="float64")
    return float(np.sqrt(np.mean(x ** 2)))


def _said(t: speech.Transcript) -> list[str]:
    return [w for word in t.words for w in word.said]


def _canonical(text: str, world: World) -> str:
    from skyspec.translator import translate
    try:
        return translate(text, world).canonical
    except InputError as e:
        return f"refused: {e.message}"


def _spoken_set(ms: list[Mission], workdir: Path, typed: bool) -> list[dict]:
    rows = []
    for i, m in enumerate(ms):
        voice, rate, noisy = VOICES[i % 2], RATES[(i // 2) % 2], (i // 4) % 2 == 1
        text, ref, regions = script(m.sentence, m.world)
        wav = workdir / f"m{i:02d}.wav"
        snr = synthesize(text, wav, voice, rate, SNR_DB if noisy else None, seed=i)
        rows.append(dict(i=i, mission=m, voice=voice, rate=rate, noisy=noisy, snr=snr, ref=ref, regions=regions,
                         kinds=word_kinds(m.sentence, m.world),
                         wav=wav, typed=_canonical(m.sentence, m.world) if typed else None))
    return rows


LANGUAGE_WEIGHTS = (6.5, 9.0, 12.0, 15.0)


GATES = ("before", "joins unsure", "joins")


def _asked(t: speech.Transcript, gate: str) -> bool:
    """Whether the station asks back. "joins": as shipped; "joins unsure": without the next readings' disagreement
    on the words that join two visits; "before": without any check of those words."""
    only_joins = lambda w: w.joins and w.text not in speech.CONNECTIVES and not w.region and not w.number
    questions = t.questions if gate != "before" else [w for w in t.questions if not only_joins(w)]
    return bool(questions) or bool(t.doubt and (gate == "joins" or t.doubt.kind != "join"))


def _outcomes(per: list[tuple[dict, speech.Transcript, str]], gate: str) -> dict:
    """Shares of the missions (whose typed sentence the translator reads) flown as typed, asked back, refused by
    the translator, and translated to another mission without a question."""
    kinds = ["typed", "asked", "refused", "wrong"]
    count = {k: 0 for k in kinds}
    sel = [(r, t, spoken) for r, t, spoken in per if not r["typed"].startswith("refused")]
    for r, t, spoken in sel:
        count["asked" if _asked(t, gate) else "typed" if spoken == r["typed"] else "refused"
              if spoken.startswith("refused") else "wrong"] += 1
    return {k: count[k] / max(1, len(sel)) for k in kinds}


def tune(n: int, workdir: Path, settings: list[dict] | None = None, translate: bool = False) -> list[tuple[dict, dict]]:
    """WER (all, clean, noisy), region names and real-time factor of the world LM per setting (each on top of
    ``speech.DECODER``, or a ``speech.Recognizer`` argument such as ``classes`` or ``mode``; by default the language
    weights), on tuning missions (not the benchmark's); with ``translate``, what the station does with each
    mission under each of GATES. Each recording is decoded by every setting in turn, so that the load of the
    shared machine weighs on their real-time factors alike."""
    import jiwer
    settings = settings or [{"lw": lw} for lw in LANGUAGE_WEIGHTS]
    rows = _spoken_set(missions(n, tuning=True), workdir, typed=translate)
    recs: dict[tuple[int, str], speech.Recognizer] = {}
    per: list[list] = [[] for _ in settings]
    for r in rows:
        samples = speech.load_audio(r["wav"])
        for k, setting in enumerate(settings):
            key = (k, r["mission"].world_name)
            if key not in recs:
                recs[key] = speech.Recognizer(r["mission"].world, **({"mode": "lm"} | setting))
            t = recs[key].transcribe(samples)
            heard = [w.region for w in t.words if w.region]
            ok = sum(b.size for b in difflib.SequenceMatcher(None, r["regions"], heard).get_matching_blocks())
            per[k].append((r, t, " ".join(_said(t)), ok, _canonical(t.text, r["mission"].world) if translate else ""))
    out = []
    for setting, got in zip(settings, per):
        wer = lambda sel: jiwer.wer([" ".join(p[0]["ref"]) for p in sel], [p[2] for p in sel])
        m = dict(wer=wer(got), clean=wer([p for p in got if not p[0]["noisy"]]),
                 noisy=wer([p for p in got if p[0]["noisy"]]),
                 regions=sum(p[3] for p in got) / max(1, sum(len(p[0]["regions"]) for p in got)),
                 rtf=sum(p[1].decode_s for p in got) / sum(p[1].audio_s for p in got),
                 cpu_rtf=sum(p[1].cpu_s for p in got) / sum(p[1].audio_s for p in got))
        if translate:
            flown = [(p[0], p[1], p[4]) for p in got]
            m |= {g: _outcomes(flown, g) for g in GATES}
            m["wrong"] = [(p[0]["mission"].sentence, p[1].text) for p in got if not _asked(p[1], "joins")
                          and not p[4].startswith("refused") and not p[0]["typed"].startswith("refused")
                          and p[4] != p[0]["typed"]]
        out.append((setting, m))
    return out


ENROLLED = "world LM, enrolled (espeak's voice)"


def enroll_voices(workdir: Path) -> dict[str, Path]:
    """Each benchmark voice enrolled as an operator would be (gcs/speech_enroll.py): it reads the enrollment
    prompts (the translator's generator over the SAR world, never the benchmark's sentences) at the benchmark's
    rates, noise mixed into half as in the benchmark; voice -> its MLLR transform."""
    from . import speech_enroll
    world = load_world(EXAMPLES / "sar.world.yaml")
    said = speech_enroll.prompts(world)
    out = {}
    for voice in VOICES:
        folder = workdir / f"enroll-{voice}"
        folder.mkdir()
        wavs = [folder / f"p{i:02d}.wav" for i in range(len(said))]
        for i, (p, wav) in enumerate(zip(said, wavs)):
            synthesize(p.text, wav, voice, RATES[i % 2], SNR_DB if i % 4 >= 2 else None, seed=i)
        out[voice] = speech_enroll.enroll(wavs, said, world, out=folder / "mllr_matrix")
    return out


def run(n: int, workdir: Path, grammar: bool = False, enroll: bool = False, baseline: dict | None = None) -> dict:
    """Speak the missions, recognize them with the world LM and the generic one (and the grammar; the world LM
    with each voice enrolled; the world LM with ``baseline`` decoder settings, to compare a change in one run):
    per-mission results."""
    modes = {"world LM": dict(mode="lm"), "generic en-us LM": None} | ({"world grammar": dict(mode="grammar")}
                                                                      if grammar else {})
    transforms = enroll_voices(workdir) if enroll else {}
    if enroll:
        modes[ENROLLED] = dict(mode="lm", enrolled=True)
    if baseline:
        modes[f"world LM, before: {json.dumps(baseline)}"] = dict(mode="lm", config=baseline)
    recs: dict[tuple, speech.Recognizer] = {}
    rows = _spoken_set(missions(n), workdir, typed=True)
    load = [os.getloadavg()[0]]
    results: dict[str, list] = {label: [] for label in modes}
    for r in rows:              # each recording by every recognizer in turn: the machine's load weighs on them alike
        samples = speech.load_audio(r["wav"])
        for label, cfg in modes.items():
            per = results[label]
            key = (label, r["mission"].world_name, r["voice"] if cfg and cfg.get("enrolled") else None)
            if cfg is not None and key not in recs:      # never the operator's own enrollment from the cache
                recs[key] = speech.Recognizer(r["mission"].world, cfg["mode"], **cfg.get("config", {}),
                                              **({"mllr": str(transforms[r["voice"]])} if key[2] else {}))
            rec = _generic() if cfg is None else recs[key]
            t = rec.transcribe(samples)
            hyp = _said(t) if cfg is not None else t.text.split()
            regions_heard = [w.region for w in t.words if w.region]
            ok = sum(b.size for b in difflib.SequenceMatcher(None, r["regions"], regions_heard).get_matching_blocks())
            entry = dict(wer_ref=" ".join(r["ref"]), wer_hyp=" ".join(hyp), kinds=r["kinds"],
                         regions=len(r["regions"]), regions_ok=ok,
                         audio_s=t.audio_s, decode_s=t.decode_s, cpu_s=t.cpu_s, noisy=r["noisy"], transcript=t.text)
            if cfg is not None and cfg["mode"] == "lm":
                entry["asked"] = bool(t.questions or t.doubt)
                entry["asked_before_joins"] = _asked(t, "before")
                entry["asked_doubt"] = bool(t.doubt and not t.questions)
                # translated either way: what the question back saves is counted apart
                entry["spoken"] = _canonical(t.text, r["mission"].world)
                entry["typed"] = r["typed"]
                entry["questions"] = [(w.text, round(w.confidence, 2)) for w in t.questions]
                entry["doubt"] = [t.doubt.heard, t.doubt.other] if t.doubt else None
            per.append(entry)
    load.append(os.getloadavg()[0])
    return dict(n=len(rows), summary=summarize(results), results=results, rows=rows, load=load)


def summarize(results: dict) -> dict:
    """Per recognizer, clean, noisy and all: WER, regions heard right, real-time factor; with the world LM, how
    often the spoken translation matched the typed one, was asked back or refused."""
    import jiwer
    summary = {}
    for label, per in results.items():
        s = {}
        for part, sel in (("clean", [p for p in per if not p["noisy"]]), ("noisy", [p for p in per if p["noisy"]]),
                          ("all", per)):
            if not sel:
                continue
            s[part] = dict(n=len(sel), wer=jiwer.wer([p["wer_ref"] for p in sel], [p["wer_hyp"] for p in sel]),
                           regions=sum(p["regions_ok"] for p in sel) / max(1, sum(p["regions"] for p in sel)),
                           rtf=sum(p["decode_s"] for p in sel) / sum(p["audio_s"] for p in sel),
                           cpu_rtf=sum(p["cpu_s"] for p in sel) / sum(p["audio_s"] for p in sel))
        if "spoken" in per[0]:
            typed_ok = [p for p in per if not p["typed"].startswith("refused")]
            share = lambda cond: sum(map(cond, typed_ok)) / len(typed_ok)
            s["typed_ok"] = len(typed_ok)
            wrong = lambda p: not p["spoken"].startswith("refused") and p["spoken"] != p["typed"]
            s["same"] = share(lambda p: not p["asked"] and p["spoken"] == p["typed"])
            s["asked"] = share(lambda p: p["asked"])
            s["asked_doubt"] = share(lambda p: p["asked_doubt"])
            s["refused"] = share(lambda p: not p["asked"] and p["spoken"].startswith("refused"))
            s["different"] = share(lambda p: not p["asked"] and wrong(p))
            # what each question back stopped: without it these would have flown another mission
            s["stopped_wrong"] = share(lambda p: p["asked"] and wrong(p))
            s["stopped_by_doubt"] = share(lambda p: p["asked_doubt"] and wrong(p))
            s["asked_but_right"] = share(lambda p: p["asked"] and p["spoken"] == p["typed"])
            # the same decodes without the check of the words that join two visits
            s["same_before_joins"] = share(lambda p: not p["asked_before_joins"] and p["spoken"] == p["typed"])
            s["different_before_joins"] = share(lambda p: not p["asked_before_joins"] and wrong(p))
        summary[label] = s
    return summary



class _Generic:
    """pocketsphinx as shipped: the generic English LM and full dictionary (the baseline)."""

    def __init__(self):
        from pocketsphinx import Decoder
        self._d = Decoder(loglevel="FATAL", bestpath=True, **speech.DECODER)

    def transcribe(self, samples):
        pcm = (np.clip(samples, -1.0, 1.0) * 32767).astype("<i2").tobytes()
        t0, c0 = time.perf_counter(), time.thread_time()
        self._d.start_utt()
        self._d.process_raw(pcm, full_utt=True)
        self._d.end_utt()
        hyp = self._d.hyp()
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
        text = " ".join(speech.plain_words(hyp.hypstr)) if hyp else ""
        return speech.Transcript(text, (), len(samples) / speech.SAMPLE_RATE, wall, "generic", cpu_s=cpu)


_GENERIC: list[_Generic] = []


def _generic() -> _Generic:
    if not _GENERIC:
        _GENERIC.append(_Generic())
    return _GENERIC[0]


def report(res: dict, command: str) -> str:
    """The 'Spoken missions' markdown section, with the command that made it."""
    lines = ["## Spoken missions", "",
             f"`{command}` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, this 2-core CPU shared with other work: "
             f"load average {res['load'][0]:.1f} as the decoding began, {res['load'][-1]:.1f} as it ended; the wall "
             "real-time factor counts that load, the CPU one is the decoding thread's own time). "
             f"{res['n']} missions: the example missions' instructions and held-out sentences of "
             "`translator/data/freeform_test.jsonl` over the example worlds (the recognizer's corpus is the "
             "translator's training sentences, never these), spoken by espeak-ng with voices "
             f"{', '.join(VOICES)} at {RATES[0]} and {RATES[1]} words/min, 16 kHz mono by sox, white noise at "
             f"{SNR_DB:.0f} dB SNR mixed into half. Targets (issue 17): WER <= 10% clean, <= 15% noisy; region "
             "names >= 98%; spoken translation == typed translation >= 90%; at least 3x faster than real time "
             "(real-time factor <= 0.33).", "",
             "| recognizer | WER clean | WER noisy | region names right | real-time factor (wall) | real-time factor (CPU) |",
             "| --- | --- | --- | --- | --- | --- |"]
    for label, s in res["summary"].items():
        regions = f"{100 * s['all']['regions']:.1f}%" if label != "generic en-us LM" else "n/a (no region words)"
        wer = lambda part: f"{100 * s[part]['wer']:.1f}%" if part in s else "n/a"
        lines.append(f"| {label} | {wer('clean')} | {wer('noisy')} | "
                     f"{regions} | {s['all']['rtf']:.3f} | {s['all']['cpu_rtf']:.3f} |")
    s = res["summary"]["world LM"]
    n = s["typed_ok"]
    pct = lambda share: f"{100 * share:.1f}% ({round(share * n)})"
    lines += ["", f"Spoken -> translated with the world LM, over the {n} missions whose typed sentence the "
              f"translator reads: **{pct(s['same'])}** translate exactly as typed (canonical STL) with no question; "
              f"{pct(s['asked'])} are asked back: a region name, number or connective heard below confidence "
              f"{speech.CONFIDENCE}, or (for {pct(s['asked_doubt'])}) a region that may be misheard: the recognizer's "
              f"next {speech.NBEST} readings name another region, or small words sound like a region's name; "
              f"{pct(s['refused'])} are refused by the "
              "translator's own checks (a region left out, a contradiction, no time limit); and "
              f"**{pct(s['different'])} translate to a different mission without a question** (silently wrong). "
              f"Of the questions, {pct(s['stopped_wrong'])} stopped a transcript that would have translated to a "
              f"different mission ({pct(s['stopped_by_doubt'])} by the readings' disagreement alone), and "
              f"{pct(s['asked_but_right'])} asked about a transcript that would have translated right. "
              "Without the check of the words that join two visits (the same decodes): "
              f"{pct(s['same_before_joins'])} as typed, {pct(s['different_before_joins'])} silently wrong."]
    if ENROLLED in res["summary"]:
        s = res["summary"][ENROLLED]
        lines += ["", f"With each voice enrolled (20 prompts of the translator's generator read by the same espeak-ng "
                  f"voice, so the enrolled speaker is the benchmark's: a best case for an operator who enrolled): "
                  f"**{pct(s['same'])}** as typed, {pct(s['asked'])} asked back, {pct(s['refused'])} refused, "
                  f"**{pct(s['different'])} silently wrong**."]
    lines += ["", "Which words are heard wrong (substituted or deleted, by what the word said was; inserted words "
              "apart), share of that kind said and of all errors:", "",
              "| recognizer | " + " | ".join(KINDS) + " | inserted | most frequent (said -> heard) |",
              "| --- " * (len(KINDS) + 3) + "|"]
    for label, per in res["results"].items():
        if label == "generic en-us LM":
            continue
        e = word_errors([(p["wer_ref"].split(), p["kinds"], p["wer_hyp"].split()) for p in per])
        wrong = {k: c.get("substituted", 0) + c.get("deleted", 0) for k, c in e["kinds"].items()}
        total = sum(wrong.values()) + e["inserted"]
        cells = [f"{wrong[k]}/{e['kinds'][k]['said']} ({100 * wrong[k] / total:.0f}%)" for k in KINDS]
        top = ", ".join(f"{a or '-'} -> {b or '-'} ({n})" for (a, b), n in e["confusions"][:6])
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {e['inserted']} ({100 * e['inserted'] / total:.0f}%) "
                     f"| {top} |")
    misheard = [p for p in res["results"]["world LM"] if p["wer_ref"] != p["wer_hyp"]]
    lines += ["", f"The first {min(12, len(misheard))} of {len(misheard)} missions misheard by the world LM "
              "(said / transcript):", ""]
    for p in misheard[:12]:
        lines.append(f"- `{p['wer_ref']}` / `{p['transcript']}`" + (" (asked back)" if p.get("asked") else ""))
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Run the benchmark and print (or write) its section."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=BENCHMARK_N)
    ap.add_argument("--out", help="replace the 'Spoken missions' section of this markdown file")
    ap.add_argument("--json", help="write the raw results here")
    ap.add_argument("--grammar", action="store_true", help="also the JSGF grammar (slow: minutes a mission)")
    ap.add_argument("--enroll", action="store_true",
                    help="also the world LM with each voice enrolled (gcs/speech_enroll.py; needs sphinxtrain)")
    ap.add_argument("--baseline", metavar="JSON", help="also the world LM with these decoder settings (a JSON object "
                    "on top of the shipped ones): a change and what it replaced, side by side in one run")
    ap.add_argument("--tune", type=int, metavar="N", help="only: WER per decoder setting on N tuning missions")
    ap.add_argument("--translate", action="store_true",
                    help="with --tune: also translate each transcript and count what the station does with it")
    ap.add_argument("--settings", nargs="+", metavar="JSON",
                    help="with --tune: decoder settings to compare, each a JSON object on top of the shipped ones "
                         "(default: the language weights)")
    args = ap.parse_args(argv)
    if args.tune:
        with tempfile.TemporaryDirectory() as tmp:
            for setting, m in tune(args.tune, Path(tmp), [json.loads(x) for x in args.settings or []], args.translate):
                gates = "".join(f" {' / '.join(f'{100 * m[g][k]:.1f}%' for k in ('typed', 'asked', 'refused', 'wrong'))} |"
                                for g in GATES if g in m)
                print(f"| `{json.dumps(setting)}` | {100 * m['wer']:.1f}% | {100 * m['clean']:.1f}% | "
                      f"{100 * m['noisy']:.1f}% | {100 * m['regions']:.1f}% | {m['rtf']:.3f} | {m['cpu_rtf']:.3f} |{gates}")
                for said, heard in m.get("wrong", []):
                    print(f"  silently wrong: {said!r} heard {heard!r}")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        res = run(args.n, Path(tmp), args.grammar, args.enroll, json.loads(args.baseline) if args.baseline else None)
    command = "python -m skyspec.gcs.speech_bench" + (f" --n {args.n}" if args.n != 64 else "") + \
              (" --grammar" if args.grammar else "") + (" --enroll" if args.enroll else "") + \
              (f" --baseline '{args.baseline}'" if args.baseline else "") + \
              (f" --out {args.out}" if args.out else "")
    text = report(res, command)
    print(text)
    if args.json:
        rows = [{k: (str(v) if isinstance(v, (Path, Mission)) else v) for k, v in r.items()} for r in res["rows"]]
        Path(args.json).write_text(json.dumps({"summary": res["summary"], "results": res["results"], "rows": rows},
                                              indent=1, default=str))
    if args.out:
        path = Path(args.out)
        old = path.read_text() if path.exists() else ""
        before, _, section = old.partition("## Spoken missions\n")
        following = re.search(r"(?m)^## ", section)      # the sections after this one stay
        after = section[following.start():] if following else ""
        path.write_text(before.rstrip("\n") + "\n\n" + text + ("\n" + after if after else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
