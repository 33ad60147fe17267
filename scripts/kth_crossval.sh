#!/usr/bin/env bash
# Leave-one-desk-out cross-validation on the 42 annotated KTH desk scenes:
# local features only (no edges) against the CRF with context, each under
# exact MAP (junction tree), ICM and loopy BP, with the default learning
# options (L2 strengths chosen inside each fold's training desks). Writes the
# dataset, the two reports and their JSON to OUT_DIR.
#
#   scripts/kth_crossval.sh [KTH_DIR] [OUT_DIR]
#
# Environment: BUILD_DIR (default build/), CONTEXT_RANGE (metres, default 0.6),
# TRAIN_FLAGS (extra flags for pgm crossval, default none).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
KTH_DIR="${1:-$ROOT/../shared/data/kth-desk-scenes}"
OUT_DIR="${2:-$ROOT/build/kth-crossval}"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
CONTEXT_RANGE="${CONTEXT_RANGE:-0.6}"
read -r -a TRAIN <<< "${TRAIN_FLAGS:-}"

if [[ ! -d "$KTH_DIR" ]]; then
  echo "kth_crossval: no scene directory at $KTH_DIR" >&2
  exit 1
fi
cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" --target pgm_app anchoring_app -j "$(nproc)" >/dev/null
PGM="$BUILD_DIR/apps/pgm/pgm"
ANCHORING="$BUILD_DIR/apps/anchoring/anchoring"

mkdir -p "$OUT_DIR"
DATASET="$OUT_DIR/kth-desk-scenes.dataset"
"$ANCHORING" import-kth "$KTH_DIR" --out "$DATASET" --context-range "$CONTEXT_RANGE"

METHODS=junction-tree,icm,lbp
echo "kth_crossval: unary only" >&2
"$PGM" crossval "$DATASET" --methods "$METHODS" --unary-only --quiet --json "$OUT_DIR/unary.json" "${TRAIN[@]}" \
  > "$OUT_DIR/unary.txt"
echo "kth_crossval: CRF with context" >&2
"$PGM" crossval "$DATASET" --methods "$METHODS" --quiet --json "$OUT_DIR/crf.json" "${TRAIN[@]}" \
  > "$OUT_DIR/crf.txt"
for f in unary crf; do
  echo "== $f"
  cat "$OUT_DIR/$f.txt"
done
