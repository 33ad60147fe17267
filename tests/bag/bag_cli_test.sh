#!/usr/bin/env bash
# The bag commands from the command line: simulate -> export-bag -> import-bag
# gives the same `anchoring run` events; python3-rosbag reads the bags the
# project writes (export-bag and run --bag) with the expected topics and
# message counts; missing topics fail with a one-line message and status 1.
set -euo pipefail
APP="$1"
CHECK="$2"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$APP" simulate --out "$WORK/sim" --scenes 1 --seed 5 --min-stops 2 --max-stops 2 --dwell-time 6 \
  --fluents 1 --removals 1 >/dev/null
REC="$WORK/sim/scene_01"
"$APP" train "$REC" --out "$WORK/model.json" -q >/dev/null

"$APP" export-bag "$REC" --out "$WORK/s.bag" -q > "$WORK/export.txt"
"$APP" import-bag "$WORK/s.bag" --out "$WORK/back" -q > "$WORK/import.txt"
grep -q "^written: $WORK/back" "$WORK/import.txt" || fail "import-bag summary: $(cat "$WORK/import.txt")"

"$APP" run "$REC" --model "$WORK/model.json" --out "$WORK/run1" -q --bag "$WORK/world.bag" >/dev/null 2>&1
"$APP" run "$WORK/back" --model "$WORK/model.json" --out "$WORK/run2" -q >/dev/null 2>&1
cmp "$WORK/run1/events.jsonl" "$WORK/run2/events.jsonl" || fail "run gives other events on the imported recording"
[[ -s "$WORK/run1/events.jsonl" ]] || fail "no events"

# Message counts from the recording itself.
frames=$(grep -c '"type":"frame"' "$REC/recording.jsonl")
clouds=$(grep -c '"cloud":' "$REC/recording.jsonl")
tables=$(grep -c '"table":' "$REC/recording.jsonl")
others=$(grep -c -E '"type":"(fluent|truth)"' "$REC/recording.jsonl")
with_truth=$(grep '"type":"frame"' "$REC/recording.jsonl" | grep -c '"truth":' || true)
annotations=$((1 + others + with_truth))
status=0
/usr/bin/python3 "$CHECK" "$WORK/s.bag" \
  "/tf=tf2_msgs/TFMessage:$frames" \
  "/anchoring/detections=visualization_msgs/MarkerArray:$frames" \
  "/camera/depth/camera_info=sensor_msgs/CameraInfo:$frames" \
  "/camera/depth/points=sensor_msgs/PointCloud2:$clouds" \
  "/anchoring/table=geometry_msgs/PolygonStamped:$tables" \
  "/anchoring/recording=std_msgs/String:$annotations" || status=$?
if [[ $status -eq 77 ]]; then echo "python3-rosbag missing: bag reading check skipped"; else [[ $status -eq 0 ]] || fail "export-bag bag"; fi
# Every anchor destroyed or merged away is deleted from RViz (box and label).
gone=$(grep -c -E '"kind":"(destroy|merge)"' "$WORK/run1/events.jsonl" || true)
[[ $gone -gt 0 ]] || fail "the scene has no destroyed or merged anchor to delete"
status=0
/usr/bin/python3 "$CHECK" "$WORK/world.bag" "DELETES=$((2 * gone))" \
  "/tf=tf2_msgs/TFMessage:$frames" \
  "/anchoring/world=visualization_msgs/MarkerArray:$frames" || status=$?
if [[ $status -ne 77 ]]; then [[ $status -eq 0 ]] || fail "run --bag bag"; fi

# A bag without the detections topic, and one without transforms.
"$APP" export-bag "$REC" --out "$WORK/other.bag" -q --detections-topic /other/detections --tf-topic /other/tf >/dev/null
set +e
msg=$("$APP" import-bag "$WORK/other.bag" --out "$WORK/x" -q 2>&1 >/dev/null); rc=$?
set -e
[[ $rc -eq 1 ]] || fail "missing detections: status $rc"
[[ "$msg" == *"no messages on topic /anchoring/detections"* ]] || fail "missing detections: $msg"
[[ $(printf '%s\n' "$msg" | wc -l) -eq 1 ]] || fail "not one line: $msg"
set +e
msg=$("$APP" import-bag "$WORK/other.bag" --out "$WORK/x" -q --detections-topic /other/detections 2>&1 >/dev/null); rc=$?
set -e
[[ $rc -eq 1 ]] || fail "missing tf: status $rc"
[[ "$msg" == *"no messages on topic /tf or /tf_static"* ]] || fail "missing tf: $msg"
[[ ! -e "$WORK/x" ]] || fail "a failed import left $WORK/x"
# With the topics named, it imports.
"$APP" import-bag "$WORK/other.bag" --out "$WORK/x" -q --detections-topic /other/detections --tf-topic /other/tf >/dev/null
echo "bag CLI test passed ($frames frames, $clouds clouds)"
