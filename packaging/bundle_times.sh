#!/usr/bin/env bash
# The bundle's start-up and planning times side by side with the checkout's (packaging/README.md):
#   packaging/bundle_times.sh [FULL_BUNDLE [LITE_BUNDLE]]   (default: dist/skyspec/skyspec)
# Each command in rounds (checkout, bundles), wall seconds by /usr/bin/time; the load average before and after.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=${PY:-$ROOT/.venv/bin/python}
declare -A CMD=([checkout]="env PYTHONPATH=$ROOT $PY -m skyspec.gcs" [full]=${1:-$ROOT/dist/skyspec/skyspec})
SIDES=(checkout full)
[ $# -ge 2 ] && CMD[lite]=$2 && SIDES+=(lite)
EX=$ROOT/missions/examples
TMP=$(mktemp -d)
cd "$TMP" || exit 1
export QT_QPA_PLATFORM=offscreen
unset PYTHONPATH
t() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for s in "${SIDES[@]:1}"; do echo "$s: $(du -sh "$(dirname "${CMD[$s]}")" | cut -f1)"; done
for round in 1 2 3; do for s in "${SIDES[@]}"; do echo "$round $s plan --help: $(t ${CMD[$s]} plan --help) s"; done; done
for round in 1 2; do for s in "${SIDES[@]}"; do
    echo "$round $s plan sar: $(t ${CMD[$s]} plan --mission "$EX/sar.mission.yaml" --json) s"; done; done
for round in 1 2; do for s in "${SIDES[@]}"; do   # the first round extracts the MiniLM base into a fresh cache
    echo "$round $s translate: $(SKYSPEC_CACHE=$TMP/cache-$s t ${CMD[$s]} translate \
        'reach the goal within 20 s and avoid the obstacle' --world "$EX/task3.mission.yaml" --json) s"; done; done
for s in "${SIDES[@]}"; do echo "$s ui --quit-after 2: $(t ${CMD[$s]} ui --no-connect --log "$TMP/$s.mcap" --quit-after 2) s"; done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$TMP"
