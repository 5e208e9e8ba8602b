"""skyspec speech prompts [--world FILE] [--json]            (the sentences to read for enrollment)
skyspec speech enroll --recordings DIR [--world FILE] [--json]   (p00.wav ... one per prompt: the operator's voice)

After enrolling, every spoken mission of this user (translate/fly --audio, the station's push-to-talk) is
recognized with the operator's MLLR transform (gcs/speech_enroll.py)."""
from __future__ import annotations

from pathlib import Path

from skyspec.missions.errors import InputError
from skyspec.missions.world import load_world

from . import emit

DEFAULT_WORLD = Path(__file__).resolve().parent.parent.parent / "missions" / "examples" / "sar.world.yaml"


def register(sub) -> None:
    """Add `skyspec speech prompts|enroll`."""
    p = sub.add_parser("speech", help="speaker enrollment for spoken missions (prompts, enroll)",
                       description="Read the prompts aloud, one recording each (p00.wav, p01.wav, ...), then "
                                   "'skyspec speech enroll --recordings DIR'.")
    p.add_argument("action", choices=["prompts", "enroll"])
    p.add_argument("--recordings", help="with enroll: the folder of recordings p00.wav, p01.wav, ... one per prompt")
    p.add_argument("--world", help="world whose region names the prompts say (default: the SAR example world)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=handle)


def handle(args) -> int:
    """Print the prompts, or enroll from their recordings."""
    from skyspec.gcs import speech_enroll
    world = load_world(args.world or DEFAULT_WORLD)
    prompts = speech_enroll.prompts(world)
    if args.action == "prompts":
        emit(args, {"prompts": [{"file": f"p{i:02d}.wav", "text": p.text} for i, p in enumerate(prompts)]},
             "\n".join(f"p{i:02d}.wav  {p.text}" for i, p in enumerate(prompts)))
        return 0
    if not args.recordings:
        raise InputError("enroll needs --recordings DIR", where="--recordings",
                         expected="a folder of recordings p00.wav ... one per prompt of 'skyspec speech prompts'")
    folder = Path(args.recordings)
    recordings = [folder / f"p{i:02d}.wav" for i in range(len(prompts))]
    missing = [r.name for r in recordings if not r.exists()]
    if missing:
        raise InputError(f"{folder} lacks {', '.join(missing)}", where=str(folder),
                         expected=f"one recording per prompt: p00.wav ... p{len(prompts) - 1:02d}.wav")
    out = speech_enroll.enroll(recordings, prompts, world)
    emit(args, {"transform": str(out), "prompts": len(prompts)},
         f"enrolled: {out} (from {len(prompts)} prompts); spoken missions now use it (delete it to stop)")
    return 0
