"""`skyspec VERB ...`. Each verb lives in its own module with ``register(subparsers)``;
the handler returns an exit code. Exit codes: 0 done, 2 bad input, 3 infeasible or
unrepairable, 4 verification failed, 1 anything else. ``--json`` prints one JSON object."""
from __future__ import annotations

import argparse
import importlib
import json
import re
import sys

from skyspec.missions.errors import InputError, SkyspecError

from .extras import missing

# Verb modules, in the order `skyspec --help` lists them. Each room's owner adds its line.
VERBS = ["world", "stl", "translate", "plan", "repair", "verify", "fly", "regress", "sitl", "ui", "demo", "doctor",
         "speech"]
# Names a verb is called by other than its module's (add_parser aliases).
CALLED = {"station": "ui"}


class _Parser(argparse.ArgumentParser):
    json_wanted = False   # set by main: a bad flag with --json still prints one JSON object

    def error(self, message: str):  # argparse's own exit code (2) is ours too
        self.print_usage(sys.stderr)
        if _Parser.json_wanted:
            flag = re.match(r"argument ([^:]+):", message)   # argparse names the flag it refused
            print(json.dumps({"error": message, "where": flag.group(1).split("/")[-1] if flag else "command line",
                              "expected": None, "exit_code": 2}))
        print(f"skyspec: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The whole command line; given ``argv`` that names a verb, only that verb's module is
    imported (start-up: `skyspec plan` never loads the SITL's MAVLink dialects)."""
    parser = _Parser(prog="skyspec", description="Natural language -> STL -> plan -> verified flight.")
    sub = parser.add_subparsers(dest="verb", required=True, parser_class=_Parser)
    first = argv[0] if argv else None
    verb = CALLED.get(first, first)
    for name in [verb] if verb in VERBS else VERBS:
        try:
            importlib.import_module(f"skyspec.gcs.cli.{name}").register(sub)
        except ModuleNotFoundError as e:   # a room whose extra is not installed: the verb says so when called
            error = missing(name, e)
            if error is None:
                raise
            _unavailable(sub, name, error)
    return parser


def _unavailable(sub, name: str, error: SkyspecError) -> None:
    """``skyspec NAME ...`` for a verb whose room cannot be imported here: any arguments, then ``error``."""
    aliases = [a for a, v in CALLED.items() if v == name]
    p = sub.add_parser(aliases[0] if aliases else name, aliases=[name] if aliases else [],
                       help=f"(unavailable: {error.expected})", add_help=False, prefix_chars="\0")
    p.add_argument("rest", nargs="*")   # no prefix chars: every argument, flags too, lands here
    p.set_defaults(handler=lambda args: _raise(error), json=_Parser.json_wanted)


def _raise(error: SkyspecError):
    raise error


def emit(args, payload: dict, text: str) -> None:
    """One JSON object with --json, else the human text."""
    if getattr(args, "json", False):
        print(json.dumps(payload, default=_jsonable))
    else:
        print(text)


def spec_inputs(args, verb: str, flag: str = "spec"):
    """(mission | None, world, Spec) from ``--mission FILE`` and/or ``--world FILE`` with
    ``--<flag> TEXT`` (which overrides the mission's STL); refused before any work when incomplete."""
    from skyspec.missions.spec import bind
    from skyspec.missions.world import load_mission, load_world
    given = getattr(args, flag)
    if not args.mission and not (args.world and given):
        raise InputError(f"nothing to {verb}", where=verb, expected=f"--mission FILE, or --world FILE with --{flag} TEXT")
    mission = load_mission(args.mission) if args.mission else None
    world = load_world(args.world) if args.world else mission.world
    text = given or (mission.stl if mission else None)
    if not text:
        raise InputError(f"mission {args.mission} has no stl field", where=args.mission, expected=f"--{flag} TEXT")
    return mission, world, bind(text, world, source=f"--{flag}" if given else f"{args.mission}:stl")


def _jsonable(o):
    try:
        import numpy as np
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, np.generic):
            return o.item()
    except ImportError:
        pass
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def main(argv: list[str] | None = None) -> int:
    """Run ``skyspec ARGV``: parse, call the verb's handler, turn a located error into its exit code."""
    argv = sys.argv[1:] if argv is None else argv
    _Parser.json_wanted = "--json" in argv
    args = build_parser(argv).parse_args(argv)
    try:
        try:
            return int(args.handler(args) or 0)
        except ModuleNotFoundError as e:   # a lazy import of a room whose extra is not installed
            error = missing(args.verb, e)
            if error is None:
                raise
            raise error from None
    except SkyspecError as e:
        if getattr(args, "json", False):
            print(json.dumps({"error": e.message, "where": e.where, "expected": e.expected, "exit_code": e.exit_code}))
        print(f"skyspec: error: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("skyspec: interrupted", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
