#!/usr/bin/env bash
# Every .h and .cc of the project is formatted as .clang-format says (Debian's clang-format 14):
# a file that is not fails the test, naming it, with the fix (`clang-format -i FILE`).
set -euo pipefail
cd "$(dirname "$0")/../.."
format="$(command -v clang-format-14 || command -v clang-format || true)"
if [[ -z "$format" ]]; then
  echo "format_test: clang-format not found (deploy/setup.sh installs it)" >&2
  exit 1
fi
mapfile -t files < <(find actor common learner python tools tests -name '*.h' -o -name '*.cc' | sort)
bad=()
for f in "${files[@]}"; do
  "$format" --style=file --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  printf 'format_test: not formatted: %s\n' "${bad[@]}" >&2
  echo "format_test: run clang-format -i on them" >&2
  exit 1
fi
echo "format_test: ${#files[@]} files formatted"
