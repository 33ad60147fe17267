#!/usr/bin/env bash
# Sets up (packages + build) and runs the main job on the bundled default
# input: every inference method on the scene-graph-like CRF, compared with
# exact junction-tree results.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
"$ROOT/scripts/setup.sh"
"$BUILD_DIR/apps/pgm/pgm" compare "$ROOT/data/models/scene_crf.uai"
