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
  bad=0
  for f in "${files[@]}"; do
    if ! "$tool" --style=file "$f" | cmp -s - "$f"; then
      echo "format.sh: $f is not formatted (run scripts/format.sh)" >&2
      bad=1
    fi
  done
  exit "$bad"
fi
"$tool" --style=file -i "${files[@]}"
