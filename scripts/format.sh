#!/usr/bin/env bash
# Formats the project's C++ sources with clang-format and the layout in
# .clang-format.  With --check, changes nothing and lists the files whose
# layout differs (exit 1 when there is one).
set -euo pipefail
cd "$(dirname "$0")/.."
tool="${CLANG_FORMAT:-clang-format}"
if ! command -v "$tool" >/dev/null; then
  echo "format.sh: $tool not found (install Debian's clang-format)" >&2
  exit 2
fi
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' 2>/dev/null || find pgm features anchoring apps tests bench python -name '*.[ch]pp')
if [[ "${1:-}" == "--check" ]]; then
  # Forty files per clang-format run, two runs at a time; each file that
  # differs is named once.
  report=$(printf '%s\0' "${files[@]}" |
           xargs -0 -n 40 -P 2 "$tool" --style=file --dry-run -Werror 2>&1 >/dev/null || true)
  bad=$(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<<"$report" | cut -d: -f1 | sort -u || true)
  if [[ -n "$bad" ]]; then
    while read -r f; do echo "format.sh: $f is not formatted (run scripts/format.sh)" >&2; done <<<"$bad"
    exit 1
  fi
  if [[ -n "$report" ]]; then
    echo "format.sh: $tool failed: $report" >&2
    exit 2
  fi
  exit 0
fi
"$tool" --style=file -i "${files[@]}"
