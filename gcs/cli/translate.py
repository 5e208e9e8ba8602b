"""skyspec translate TEXT [--world FILE] [--model PATH [--adapter PATH]] [--json]
skyspec translate --audio FILE.wav --world FILE [--json]     (a spoken mission: transcript, then the same)
skyspec translate eval FILE.jsonl [--model PATH] [--json]"""
from __future__ import annotations

from pathlib import Path

from skyspec.missions.errors import InputError
from skyspec.missions.world import load_world

from . import emit
from .numbers import whole


def register(sub) -> None:
    """Add `skyspec translate` (an instruction, a recording, or `eval FILE.jsonl`)."""
    p = sub.add_parser("translate", help="natural-language mission -> STL (or: translate eval FILE.jsonl)",
                       description="Translate an instruction, or score a JSONL file of {sentence, stl[, world]} lines "
                                   "with 'translate eval FILE.jsonl'.")
    p.add_argument("text", nargs="?", help="the instruction, or 'eval'")
    p.add_argument("--audio", help="a recording of the spoken instruction (WAV/FLAC/OGG; needs --world)")
    p.add_argument("file", nargs="?", help="with 'eval': the JSONL file to score")
    p.add_argument("--world", help="world or mission file: ground mentions to its regions, enforce its safety zones")
    p.add_argument("--model", help="a local Hugging Face causal LM directory (default: the shipped model)")
    p.add_argument("--adapter", help="a LoRA adapter directory for --model")
    p.add_argument("--limit", type=whole(1, 10**9), help="with 'eval': score only the first N lines")
    p.add_argument("--counts", action="store_true",
                   help="with 'eval': the counts only, no sentence of the file (a set scored unseen stays unseen)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=handle)


def handle(args) -> int:
    """Translate the typed or spoken instruction to STL, or score a JSONL file of them."""
    from skyspec.translator import translate
    if args.text == "eval" and args.file:
        return _eval(args)
    if args.file:
        raise InputError(f"unexpected argument {args.file!r}", where="command line",
                         expected="one quoted instruction, or 'eval FILE.jsonl'")
    world = load_world(args.world) if args.world else None
    heard = spoken_instruction(args, world)
    text = heard.text if heard else args.text
    if not text:
        raise InputError("no instruction", where="translate", expected="a quoted instruction, --audio FILE.wav, "
                                                                       "or 'eval FILE.jsonl'")
    t = translate(text, world=world, model=args.model, adapter=args.adapter)
    lines = [f"heard:     {heard.text}  (lowest word confidence {heard.confidence:.2f})"] if heard else []
    if heard and heard.uncertain:
        lines.append(f"unsure:    {', '.join(w.text for w in heard.uncertain)}  (heard below confidence "
                     f"{heard.threshold}: check the transcript)")
    lines += [f"stl:       {t.stl}", f"paper:     {t.paper}", f"canonical: {t.canonical}", f"think:     {t.think}"]
    for a in t.atoms:
        where = f" [{a.start}:{a.end}]" if a.start is not None else ""
        to = f" -> {', '.join(a.regions)} ({a.kind})" if a.regions else ""
        lines.append(f"atom:      {a.name!r}{where}{to}")
    lines += [f"added:     {s}  (world safety zone the instruction did not mention)" for s in t.added_safety]
    if t.reread:
        lines.append(f"reread:    {t.reread}  (check the STL)")
    if t.unused:
        lines.append(f"unused:    {', '.join(t.unused)}  (words the translation does not account for: check the STL)")
    lines.append(f"latency:   {t.timings_ms['total']:.0f} ms")
    emit(args, t.to_dict() | ({"speech": heard.to_dict()} if heard else {}), "\n".join(lines))
    return 0


def spoken_instruction(args, world, strict: bool = False):
    """The transcript of ``--audio`` (None without it); a region name or number heard unsure is a
    question back (exit 2), never a guess; ``strict`` (flown without review): any word heard unsure."""
    if not args.audio:
        return None
    if getattr(args, "text", None) or getattr(args, "instruction", None):
        raise InputError("both an instruction and --audio", where="command line", expected="one of them")
    if world is None:
        raise InputError("--audio needs the world", where="--audio",
                         expected="--world FILE (the recognizer listens for its region names)")
    from skyspec.gcs import speech
    heard = speech.transcribe_file(args.audio, world)
    speech.ask_back(heard, args.audio, strict)
    return heard


def _eval(args) -> int:
    from skyspec.translator.evaluate import station_eval
    payload = station_eval(Path(args.file), model=args.model, adapter=args.adapter, limit=args.limit)
    if args.counts:
        payload = {k: v for k, v in payload.items() if k not in ("misreadings", "refusals", "per_family")}
    text = [f"n={payload['n']} exact_match={100 * payload['exact_match']:.1f}% "
            f"syntax_valid={100 * payload['syntax_valid']:.1f}% refused={payload['errors']} "
            f"(of answerable: {payload['refused_answerable']}; must refuse: {payload['must_refuse']}) "
            f"silently wrong={payload['silent_wrong']} "
            f"latency p50={payload['latency_ms_p50']:.0f} ms p95={payload['latency_ms_p95']:.0f} ms"]
    text += [f"  answerable {payload['answerable']}: right {payload['right_answerable']}, silently wrong "
             f"{payload['silent_wrong_answerable']}, refused {payload['refused_answerable']}; must refuse "
             f"{payload['must_refuse']}: refused {payload['must_refuse_refused']}"]
    if not args.counts:
        text += [f"  {k:16s} n={v['n']:4d} exact_match={100 * v['exact_match']:.1f}%"
                 for k, v in payload["per_family"].items()]
        text += [f"  line {m['line']}: {m['sentence']!r}\n    expected {m['expected'] or 'a refusal'}\n    got      "
                 f"{m['got']}" for m in payload["misreadings"]]
    emit(args, payload, "\n".join(text))
    return 0
