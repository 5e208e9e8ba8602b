"""skyspec fly "INSTRUCTION" --world FILE [--sitl | --connect URL] [--repair auto|ask|never]
            [--accept-repair] [--on-interrupt auto|hold|return] [--log run.mcap] [--json]
            (or --mission FILE: world, instruction and STL)

translate -> plan -> (diagnose, repair) -> compile -> check -> upload -> fly -> verify -> log.
The SITL is the default vehicle; a real one is flown only with --connect, and only after the
mission passed verification in the SITL. Exit codes: 0 done, 2 bad input, 3 infeasible or
unrepairable, 4 verification failed, 1 link or other failure, or SIGINT/SIGTERM (the vehicle is
commanded to hold or return first, the log is closed and --json still prints its object).
With --connect a repaired STL flies only once the operator accepts it: --repair ask is the
default there, --accept-repair accepts in advance (for scripts)."""
from __future__ import annotations

import sys
from pathlib import Path

from skyspec.gcs.interrupt import ACTIONS
from skyspec.missions.errors import InputError
from skyspec.missions.world import load_mission, load_world

from . import emit
from .numbers import TIME_LIMIT
from .verify import add_disturbance_args, check_outputs, disturbances, speed_of


def register(sub) -> None:
    """Add `skyspec fly`: the instruction (typed, spoken or a mission's), the vehicle link, outputs."""
    p = sub.add_parser("fly", help="instruction -> STL -> plan -> mission -> fly (SITL) -> verify -> log")
    p.add_argument("instruction", nargs="?", help="the mission in plain language")
    p.add_argument("--audio", help="a recording of the spoken instruction (WAV/FLAC/OGG)")
    p.add_argument("--world", help="world file (or a mission file's world)")
    p.add_argument("--mission", help="mission file: world, instruction and STL (flies its STL, no translation)")
    p.add_argument("--stl", help="fly this STL instead of translating the instruction")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--sitl", action="store_true", help="fly the simulated vehicle only (the default)")
    where.add_argument("--connect", help="a real vehicle after SITL verification: udpin://0.0.0.0:14540, "
                                         "tcpout://HOST:PORT, serial:///dev/ttyUSB0:57600")
    p.add_argument("--repair", choices=("auto", "ask", "never"), default=None,
                   help="when the mission is infeasible: repair it (auto), propose and ask, or stop (never); "
                        "default auto, and ask with --connect")
    p.add_argument("--accept-repair", action="store_true",
                   help="accept a proposed repair without asking (scripts; needed for --repair auto with --connect)")
    p.add_argument("--signing-key", help="with --connect: sign the link (MAVLink 2) with the 32-byte key in this "
                                         "file (raw or 64 hex digits); the key is never printed or logged")
    p.add_argument("--on-interrupt", choices=ACTIONS, default="auto",
                   help="on SIGINT/SIGTERM mid-flight: return to launch when flying a mission, else hold (auto), "
                        "or always hold / return")
    p.add_argument("--offboard", action="store_true", help="fly the plan as an offboard setpoint stream")
    p.add_argument("--time-limit", type=TIME_LIMIT, default=30.0, help="planner time limit, CPU s of the planner (default 30)")
    add_disturbance_args(p)
    p.add_argument("--log", help="write the run's MCAP log here")
    p.add_argument("--plan-file", help="write the QGroundControl .plan here (default: next to the log)")
    p.add_argument("--png", help="write a PNG of planned vs flown")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def request(args):
    """(the pipeline's Request, the transcript of --audio or None)."""
    from skyspec.gcs.link import link_options
    from skyspec.gcs.pipeline import Request
    if not args.world and not args.mission:
        raise InputError("no world", where="fly", expected="--world FILE or --mission FILE")
    mission = load_mission(args.mission) if args.mission else None
    world = load_world(args.world) if args.world else mission.world
    from .translate import spoken_instruction
    heard = spoken_instruction(args, world, strict=True)
    instruction = (heard.text if heard else args.instruction) or (mission.instruction if mission else None)
    stl = args.stl or (mission.stl if mission and not (args.instruction or heard) else None)
    if not instruction and not stl:
        raise InputError("nothing to fly", where="fly", expected='an instruction ("search area 1 within 60 s"), '
                                                                 "--stl TEXT or --mission FILE")
    repair = args.repair or ("ask" if args.connect else "auto")
    if args.connect and repair == "auto" and not args.accept_repair:
        raise InputError("with --connect a repaired mission flies the real vehicle only once it is accepted",
                         where="--repair", expected="--repair ask (the default with --connect), or --accept-repair")
    key = link_options(args.connect, args.signing_key)
    check_outputs(args, "log", "png", "plan-file")
    plan_file = args.plan_file or (str(Path(args.log).with_suffix(".plan")) if args.log else None)
    confirm = (lambda question: True) if args.accept_repair else _ask
    return Request(world, instruction, stl, repair, args.connect, args.offboard, disturbances(args),
                   Path(args.log) if args.log else None, Path(plan_file) if plan_file else None,
                   args.time_limit, speed_of(args), confirm=confirm,
                   on_interrupt=args.on_interrupt, signing_key=key), heard


def _ask(question: str) -> bool:
    if not sys.stdin.isatty():
        print(f"{question} [y/N]: no answer (stdin is not a terminal): not flown", file=sys.stderr)
        return False
    return input(f"{question} [y/N] ").strip().lower() in ("y", "yes")


def run(args) -> int:
    """Fly the request through the whole pipeline (SITL first, the real vehicle only after it passed); its exit code."""
    from skyspec.gcs.interrupt import signals_raise
    from skyspec.gcs.pipeline import run as run_pipeline
    req, heard = request(args)
    say = (lambda stage, text: None) if args.json else _progress
    if heard:
        say("heard", f"{heard.text!r} (confidence {heard.confidence:.2f})")
    with signals_raise():
        res = run_pipeline(req, say)
    if args.png and res.verification is not None and res.plan is not None:
        from skyspec.gcs.plot import result_png
        result_png(args.png, res)
    emit(args, res.to_dict() | ({"speech": heard.to_dict()} if heard else {}), f"\n{res.summary}")
    return res.exit_code


def _progress(stage: str, text: str) -> None:
    """One line per stage on stderr; mission progress overwrites itself on a terminal."""
    from skyspec.gcs.link import PROGRESS
    if text.startswith(PROGRESS):
        if sys.stderr.isatty():
            print(f"\r[{stage:>9}] {text}  ", end="", file=sys.stderr, flush=True)
        return
    print(f"\r[{stage:>9}] {text}", file=sys.stderr, flush=True)
