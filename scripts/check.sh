#!/usr/bin/env bash
# The checks CI runs after the test suite (scripts/build.sh --test):
#  1. an AddressSanitizer + UndefinedBehaviorSanitizer build running every test;
#  2. clang-tidy (.clang-tidy) and cppcheck on the sources;
#  3. the fuzz targets: their corpora and regressions, then a fixed number of
#     runs from a fixed seed each (tests/fuzz/run.sh --ci: the same result on
#     every run of the same code, so CI cannot fail by luck).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

need=()
for p in clang-tidy cppcheck; do command -v "$p" >/dev/null || need+=("$p"); done
if [ ${#need[@]} -gt 0 ]; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need[@]}" >/dev/null
fi

echo "== sanitizers: ASan + UBSan build, whole test suite"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --preset asan -j "$jobs"

echo "== clang-tidy"
cmake -S . -B build -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
ls src/*/*.cpp apps/raycast/*.cpp | xargs -P "$jobs" -n 1 clang-tidy -p build --quiet

echo "== cppcheck"
# missingReturn: cppcheck 2.10 does not see [[noreturn]] member functions.
cppcheck --enable=warning,performance,portability --std=c++20 --inline-suppr -q --error-exitcode=1 \
  --suppress=missingReturn -Iinclude -Isrc src apps

echo "== fuzzing (deterministic, bounded)"
tests/fuzz/run.sh --ci
echo "checks passed"
