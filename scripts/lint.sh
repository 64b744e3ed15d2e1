#!/usr/bin/env bash
# The house style, checked: every tracked C++ file as clang-format (.clang-format) writes it, and
# with --tidy the .clang-tidy checks over the library, the simulator and the CLI (from the
# compile_commands.json of build/, which scripts/setup.sh makes).
# Usage: scripts/lint.sh [--fix] [--tidy]
#   --fix   reformat the files in place instead of failing on them
#   --tidy  also run clang-tidy (minutes on two cores; not part of every CI run)
set -euo pipefail
cd "$(dirname "$0")/.."

fix=0 tidy=0
for arg in "$@"; do
  case $arg in
    --fix) fix=1 ;;
    --tidy) tidy=1 ;;
    *) echo "lint: unknown option $arg (--fix, --tidy)" >&2; exit 2 ;;
  esac
done

format=$(command -v clang-format-14 || command -v clang-format || true)
[[ -n $format ]] || { echo "lint: clang-format is missing (apt-get install clang-format)" >&2; exit 2; }
# Tracked files and new ones not yet added (but not ignored ones, such as build trees).
mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h' '*.cc')
if (( fix )); then
  "$format" -i "${files[@]}"
else
  "$format" --dry-run -Werror "${files[@]}" || {
    echo "lint: the files above are not formatted: run scripts/lint.sh --fix" >&2
    exit 1
  }
fi
echo "lint: ${#files[@]} files formatted as .clang-format says"

if (( tidy )); then
  tidy_bin=$(command -v run-clang-tidy-14 || command -v run-clang-tidy || true)
  [[ -n $tidy_bin ]] || { echo "lint: run-clang-tidy is missing (apt-get install clang-tidy)" >&2; exit 2; }
  [[ -f build/compile_commands.json ]] || { echo "lint: build/compile_commands.json is missing: run scripts/setup.sh" >&2; exit 2; }
  # The library, the simulator, the CLI and the bindings; the Highway kernels (compiled once per
  # target through foreach_target) and the tests are left to the compiler's warnings.
  "$tidy_bin" -quiet -p build -j "$(nproc)" '/(core|bindings)/.*\.cpp$'
  echo "lint: clang-tidy found nothing"
fi
