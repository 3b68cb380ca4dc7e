#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) into build-fuzz/ and
# fuzzes each one in turn.
#   tests/fuzz/run.sh SECONDS [TARGET...]  fuzz each target (default: all) for SECONDS
#   tests/fuzz/run.sh --replay [TARGET...]  run the seed corpora and the regressions once
#   tests/fuzz/run.sh --ci                  what CI runs: the corpora and the regressions of fixed bugs,
#                                           then a fixed number of runs from a fixed seed per target, so
#                                           that the result is the same on every run of the same code
# New inputs go to a scratch corpus in build-fuzz/corpus/ (the committed one
# is only read); crashes, hangs and out-of-memory inputs go to
# build-fuzz/crashes/TARGET/. Exits non-zero if any target found one.
set -euo pipefail
cd "$(dirname "$0")/../.."

packages=(clang libclang-rt-dev llvm cmake make libfmt-dev libtbb-dev libpng-dev
          zlib1g-dev libtinyxml2-dev nlohmann-json3-dev  # raycast maze (src/maze)
          libgdcm-dev)                                  # raycast volume (src/volume): DICOM
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

usage() {
  echo "usage: $0 SECONDS [TARGET...] | --replay [TARGET...]" >&2
  exit 2
}
[ $# -ge 1 ] || usage
mode=fuzz
seconds=0
if [ "$1" = "--replay" ]; then
  mode=replay
elif [ "$1" = "--ci" ]; then
  mode=ci
else
  [[ "$1" =~ ^[0-9]+$ ]] || usage
  seconds=$1
fi
shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scene fuzz_png fuzz_csg fuzz_nff fuzz_mesh fuzz_revolve fuzz_maze fuzz_volume)
for t in "${targets[@]}"; do
  case "$t" in fuzz_scene | fuzz_png | fuzz_csg | fuzz_nff | fuzz_mesh | fuzz_revolve | fuzz_maze | fuzz_volume) ;; *) echo "fuzz: unknown target '$t'" >&2 && exit 2 ;; esac
done

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build build-fuzz -j "$jobs" -- --no-print-directory >/dev/null

# Readable stack traces; every sanitizer finding is fatal.
symbolizer=$(command -v llvm-symbolizer || ls /usr/bin/llvm-symbolizer-* 2>/dev/null | head -n 1 || true)
[ -n "$symbolizer" ] && export ASAN_SYMBOLIZER_PATH="$symbolizer"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# While fuzzing, skip the bugs already filed (fuzz_common.hpp); a replay checks everything.
[ "$mode" != replay ] && export RAYCAST_FUZZ_SKIP_KNOWN=1

status=0
for t in "${targets[@]}"; do
  bin=build-fuzz/$t
  if [ "$mode" = ci ]; then
    case "$t" in
      fuzz_scene) runs=60000 extra=(-dict=tests/fuzz/scene.dict -max_len=8192) ;;
      fuzz_png) runs=30000 extra=(-max_len=4096) ;;
      fuzz_csg) runs=6000 extra=(-max_len=512) ;;
      fuzz_nff) runs=800000 extra=(-dict=tests/fuzz/nff.dict -max_len=4096) ;;
      fuzz_mesh) runs=800000 extra=(-dict=tests/fuzz/mesh.dict -max_len=4096) ;;
      fuzz_revolve) runs=100000 extra=(-max_len=512) ;;
      fuzz_maze) runs=20000 extra=(-max_len=1024) ;;
      fuzz_volume) runs=20000 extra=(-dict=tests/fuzz/volume.dict -max_len=2048) ;;
    esac
    inputs=(tests/fuzz/corpus/"$t"/*)
    for r in tests/fuzz/regressions/"$t"-*; do [ -e "$r" ] && inputs+=("$r"); done
    corpus=build-fuzz/ci-corpus/$t
    rm -rf "$corpus" && mkdir -p "$corpus" build-fuzz/crashes/"$t"
    cp tests/fuzz/corpus/"$t"/* "$corpus"/
    echo "fuzz: $t: ${#inputs[@]} known inputs, then $runs runs from seed 1" >&2
    if ! "$bin" -timeout=10 -rss_limit_mb=2048 "${inputs[@]}" </dev/null >"build-fuzz/$t.ci.log" 2>&1 ||
       ! "$bin" -seed=1 -runs="$runs" -timeout=10 -rss_limit_mb=2048 -artifact_prefix=build-fuzz/crashes/"$t"/ \
         "${extra[@]}" "$corpus" </dev/null >>"build-fuzz/$t.ci.log" 2>&1; then
      echo "fuzz: $t: FAILED (see build-fuzz/$t.ci.log)" >&2
      grep -E "ERROR|SUMMARY|==== raycast|Test unit written" "build-fuzz/$t.ci.log" | tail -n 5 >&2 || true
      status=1
    fi
    continue
  fi
  if [ "$mode" = replay ]; then
    inputs=(tests/fuzz/corpus/"$t"/*)
    for r in tests/fuzz/regressions/"$t"-*; do [ -e "$r" ] && inputs+=("$r"); done
    echo "fuzz: $t: replaying ${#inputs[@]} inputs" >&2
    if ! "$bin" -timeout=10 -rss_limit_mb=2048 "${inputs[@]}" </dev/null >"build-fuzz/$t.replay.log" 2>&1; then
      echo "fuzz: $t: FAILED (see build-fuzz/$t.replay.log)" >&2
      grep -E "^Running:|ERROR|SUMMARY|==== raycast" "build-fuzz/$t.replay.log" | tail -n 5 >&2 || true
      status=1
    fi
    continue
  fi

  corpus=build-fuzz/corpus/$t
  crashes=build-fuzz/crashes/$t
  mkdir -p "$corpus" "$crashes"
  cp -n tests/fuzz/corpus/"$t"/* "$corpus"/
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$crashes/"
        -print_final_stats=1)
  case "$t" in
    fuzz_scene) args+=(-dict=tests/fuzz/scene.dict -max_len=8192) ;;
    fuzz_png) args+=(-max_len=4096) ;;
    fuzz_csg) args+=(-max_len=512) ;;
    fuzz_nff) args+=(-dict=tests/fuzz/nff.dict -max_len=4096) ;;
    fuzz_mesh) args+=(-dict=tests/fuzz/mesh.dict -max_len=4096) ;;
    fuzz_revolve) args+=(-max_len=512) ;;
    fuzz_maze) args+=(-max_len=1024) ;;
    fuzz_volume) args+=(-dict=tests/fuzz/volume.dict -max_len=2048) ;;
  esac
  log=build-fuzz/$t.log
  before=$(ls "$crashes" | wc -l)
  echo "fuzz: $t: ${seconds}s (log: $log)" >&2
  rc=0
  "$bin" "${args[@]}" "$corpus" </dev/null >"$log" 2>&1 || rc=$?
  grep -E "^stat::(number_of_executed_units|average_exec_per_sec|new_units_added)" "$log" | sed "s/^/fuzz: $t: /" >&2 || true
  after=$(ls "$crashes" | wc -l)
  if [ "$rc" -ne 0 ] || [ "$after" -gt "$before" ]; then
    status=1
    echo "fuzz: $t: FOUND A BUG (exit status $rc)" >&2
    grep -E "ERROR: |SUMMARY: |==== raycast" "$log" | head -n 5 >&2 || true
    grep -E "^artifact_prefix|Test unit written to" "$log" | sed "s/^/fuzz: $t: /" >&2 || true
  fi
done
exit $status
