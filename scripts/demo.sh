#!/usr/bin/env bash
# Sets up (packages + build) and runs the main job on the bundled default
# input: the context-aware anchoring system on a short simulated recording
# (data/demo/recording) with a model trained on other simulated scenes
# (data/demo/model.json), writing the event log, the world model, the
# blackboard of object fluents and a visual replay (replay.html, one page that
# needs no server, and last_frame.png). When data/demo is missing it is made
# first, deterministically, by `anchoring simulate` and `anchoring train`.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
"$ROOT/scripts/setup.sh"
APP="$BUILD_DIR/apps/anchoring/anchoring"
DEMO="$ROOT/data/demo"
OUT="${DEMO_OUT:-$BUILD_DIR/demo}"

if [[ ! -f "$DEMO/model.json" || ! -f "$DEMO/recording/recording.jsonl" ]]; then
  echo "demo: making the bundled input in $DEMO" >&2
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  # Four short scenes: scene_01 is the demo recording, the others train the model.
  "$APP" simulate --out "$tmp/sim" --scenes 4 --seed 2024 --min-stops 2 --max-stops 3 --dwell-time 12 \
    --width 80 --height 60 --cloud-every 6 --removals 1 >&2
  "$APP" train "$tmp/sim/scene_02" "$tmp/sim/scene_03" "$tmp/sim/scene_04" --out "$tmp/model.json" >&2
  mkdir -p "$DEMO"
  rm -rf "$DEMO/recording"
  cp -r "$tmp/sim/scene_01" "$DEMO/recording"
  cp "$tmp/model.json" "$DEMO/model.json"
fi

mkdir -p "$OUT"
rm -f "$OUT/blackboard.db"  # a fresh blackboard for every run
"$APP" run "$DEMO/recording" --model "$DEMO/model.json" --out "$OUT" --replay \
  --blackboard "$OUT/blackboard.db" --progress-every 0
echo
echo "objects on the blackboard at the end:"
"$APP" blackboard "$OUT/blackboard.db" objects
echo
echo "open these:"
echo "  replay (any browser, no server):  file://$OUT/replay.html"
echo "  last frame:                       $OUT/last_frame.png"
echo "  event log:                        $OUT/events.jsonl"
echo "  world model:                      $OUT/world.json"
echo "  blackboard (SQLite):              $OUT/blackboard.db  (query: $APP blackboard $OUT/blackboard.db history|changes|export --yaml)"
