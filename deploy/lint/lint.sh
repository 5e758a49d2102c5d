#!/usr/bin/env bash
# The project's structure checks (CTest runs them as `style.lint`):
#   - every C/C++ file is formatted as .clang-format says;
#   - no function is over 100 lines (deploy/lint/function_sizes.py);
#   - no file refers to the old design brief; docs/design.md is the reference;
#   - README.md stays a quick read (at most 200 lines).
# Usage: deploy/lint/lint.sh [SOURCE_DIR]   (default: the repository root)
# `deploy/lint/lint.sh --fix` formats the tree in place instead of checking it.
set -uo pipefail
fix=0
if [[ "${1:-}" == --fix ]]; then fix=1; shift; fi
root=$(cd "${1:-$(dirname "$0")/../..}" && pwd)
cd "$root"
failed=0
fail() { echo "lint: $*"; failed=1; }

mapfile -t sources < <(git ls-files '*.cpp' '*.hpp' '*.c' '*.h' | grep -v '^tests/fuzz/corpus/')
((${#sources[@]})) || { echo "lint: no C/C++ files found under $root (not a git checkout?)"; exit 2; }
format=$(command -v clang-format || command -v clang-format-14 || true)
[[ -n $format ]] || { echo "lint: clang-format is not installed (deploy/setup.sh installs it)"; exit 2; }

if ((fix)); then
  "$format" -i "${sources[@]}"
  echo "lint: formatted ${#sources[@]} files"
  exit 0
fi

unformatted=()
for f in "${sources[@]}"; do
  "$format" --dry-run -Werror "$f" >/dev/null 2>&1 || unformatted+=("$f")
done
((${#unformatted[@]} == 0)) ||
  fail "${#unformatted[@]} file(s) not formatted as .clang-format says (run deploy/lint/lint.sh --fix): ${unformatted[*]}"

python3 deploy/lint/function_sizes.py --max 100 "${sources[@]}" || fail "functions over 100 lines (above)"

brief=$(git grep -n -I 'DESIGN\.md' -- . ':!deploy/lint/lint.sh' || true)
[[ -z $brief ]] || fail "files refer to DESIGN.md, a brief outside the repository (docs/design.md is the reference):"$'\n'"$brief"
[[ -f docs/design.md ]] || fail "docs/design.md is missing"
readme_lines=$(wc -l <README.md)
((readme_lines <= 200)) || fail "README.md has $readme_lines lines (at most 200: details belong in docs/)"

if ((failed)); then
  echo "lint: FAILED"
  exit 1
fi
echo "lint: ${#sources[@]} C/C++ files formatted, every function at most 100 lines, docs in place"
