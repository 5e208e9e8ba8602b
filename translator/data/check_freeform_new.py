"""Check translator/data/freeform_new.jsonl: every label parses against its world, names only
region NAMES (not aliases), carries G[0:H](~R) for every no_fly/obstacle region with H the
formula's horizon, and every row has a known family. Run from the repository root:

    python translator/data/check_freeform_new.py
"""
import json
import re
import subprocess
import sys
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "translator" / "data"
FAMILIES = {"reach", "coverage", "ordered", "either", "hold", "return", "corridor",
            "authorization", "altitude", "speed", "mixed"}


def parse(r):
    return subprocess.run([sys.executable, "-c", "import sys;from gcs.cli import main;sys.exit(main())",
                           "stl", "parse", r["stl"], "--world", str(DATA / r["world"]), "--json"],
                          capture_output=True, text=True, cwd=ROOT)


def main() -> int:
    rows = [json.loads(l) for l in (DATA / "freeform_new.jsonl").read_text().splitlines() if l.strip()]
    with ThreadPoolExecutor(8) as ex:
        parsed = list(ex.map(parse, rows))
    bad = 0
    seen = set()
    for i, r in enumerate(rows, 1):
        errs = []
        if set(r) != {"sentence", "stl", "world", "family"}:
            errs.append(f"fields {sorted(r)}")
        if r["family"] not in FAMILIES:
            errs.append(f"family {r['family']}")
        if r["sentence"].lower() in seen:
            errs.append("duplicate sentence")
        seen.add(r["sentence"].lower())
        wpath = DATA / r["world"]
        world = yaml.safe_load(wpath.read_text())
        names = {g["name"]: g["kind"] for g in world["regions"]}
        p = parsed[i - 1]
        if p.returncode != 0:
            errs.append(f"parse: {p.stdout.strip() or p.stderr.strip()}")
        else:
            out = json.loads(p.stdout)
            H = out["horizon"]
            for a in out["atoms"]:
                if a["name"] not in names:
                    errs.append(f"atom {a['name']!r} is not a region name")
            bounds = [int(b) for b in re.findall(r"\[\d+:(\d+)\]", r["stl"])]
            for g, kind in names.items():
                if kind in ("no_fly", "obstacle") and f"G[0:{H}](~{g})" not in r["stl"]:
                    errs.append(f"missing safety term for {g} (H={H})")
            for m in re.finditer(r"(?:^|&)G\[0:(\d+)\]\((~?[A-Za-z_0-9]+|[xyzv]+ [<>]= -?\d+)\)", r["stl"]):
                if int(m.group(1)) != H:
                    errs.append(f"envelope term {m.group(0)} not over H={H}")
            if H < max(bounds):
                errs.append(f"horizon {H} < bound {max(bounds)}")
        if errs:
            bad += 1
            print(f"row {i}: {r['sentence']}\n  {r['stl']}\n  " + "\n  ".join(errs))
    print(f"{len(rows)} rows, {bad} bad")
    print(dict(Counter(r["family"] for r in rows)))
    print(dict(Counter(r["world"] for r in rows)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
