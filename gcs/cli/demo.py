"""skyspec demo [--out DIR]: the end-to-end job on the embedded defaults.

Flies, in the SITL, the paper's search-and-rescue mission and its Task 3 (infeasible as
given, repaired by relaxing only its deadline), each from the operator's instruction through
the embedded translator, and writes per mission an MCAP log, the QGroundControl .plan and a
PNG of planned vs flown. When the translator refuses an instruction, the demo says so and
flies the mission file's reviewed STL instead, as an operator would. No network, no
downloaded weights, no real vehicle."""
from __future__ import annotations

from pathlib import Path

from skyspec.missions import stl
from skyspec.missions.errors import SkyspecError
from skyspec.missions.world import load_mission

from . import emit
from .fly import _progress

EXAMPLES = Path(__file__).resolve().parents[2] / "missions" / "examples"
DEMO_MISSIONS = ("sar", "task3")


def register(sub) -> None:
    """Add `skyspec demo` (its output folder, --json)."""
    p = sub.add_parser("demo", help="fly the SAR mission and the repaired Task 3 end to end in the SITL")
    p.add_argument("--out", default="out/demo", help="folder for the MCAP logs, .plan files and PNGs")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def run(args) -> int:
    """Fly the SAR mission and the repaired Task 3 through the whole station; the worst exit code of the two."""
    from skyspec.gcs.pipeline import Request, run as run_pipeline, translate
    from skyspec.gcs.plot import result_png
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, worst = {}, 0
    for name in DEMO_MISSIONS:
        m = load_mission(EXAMPLES / f"{name}.mission.yaml")
        say = (lambda stage, text: None) if args.json else _progress
        say("demo", f"{name}: {m.instruction}")
        try:
            translation, stl_text, source = translate(m.instruction, m.world), None, "translator"
        except SkyspecError as e:
            translation, stl_text, source = None, m.stl, "mission file"
            say("demo", f"the translator refused the instruction ({e}); flying the mission file's STL")
        req = Request(m.world, instruction=m.instruction, stl=stl_text, repair="auto", log=out / f"{name}.mcap",
                      plan_file=out / f"{name}.plan")
        res = run_pipeline(req, say, translation=translation)
        png = result_png(out / f"{name}.png", res) if res.verification is not None else None
        d = res.to_dict()
        d["png"] = str(png) if png else None
        d["stl_source"] = source
        if res.translation and m.stl:
            d["translation_matches_mission"] = stl.equivalent_text(res.translation["stl"], m.stl)
        results[name] = d
        worst = max(worst, res.exit_code)
        if not args.json:
            print(f"\n{name}: {res.summary}" + (f" PNG: {png}." if png else "") + "\n")
    emit(args, {"missions": results, "exit_code": worst}, f"demo done; outputs in {out}/")
    return worst
