#!/usr/bin/env bash
# Every test of the project, stage by stage (README "Tests" and "Fuzzing and sanitizers"); CI
# runs it after deploy/setup.sh (.ci/run). Stops at the first stage that fails.
#
#   unit  the normal build's tests: ctest in build/ (deploy/setup.sh built it)
#   asan  ASan + UBSan build in build-asan/, its ctest without the label "multiprocess"
#         (why: below)
#   tsan  TSan build in build-tsan/: the threaded in-process tests (transport, learner, actor,
#         checkpoints, mndq_train, the worker pool and the threaded learner) and an
#         `mndq_train --actors=3 --transport=inproc --learner_threads=2` run
#   fuzz  clang libFuzzer build in build-fuzz/, each target of tests/fuzz for
#         MNDQ_FUZZ_SECONDS (60) s from its seed corpus; a crash fails the stage and leaves
#         the input in build-fuzz/artifacts/
#
#   deploy/test.sh                 all four, in that order
#   deploy/test.sh --only=asan     one stage; --only=tsan,fuzz several
set -euo pipefail
cd "$(dirname "$0")/.."

stages=(unit asan tsan fuzz)
for arg in "$@"; do
  case "$arg" in
    --only=*) IFS=, read -r -a stages <<<"${arg#--only=}" ;;
    -h | --help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown argument $arg (try --help)" >&2; exit 2 ;;
  esac
done
for s in "${stages[@]}"; do
  case "$s" in unit | asan | tsan | fuzz) ;; *) echo "test.sh: unknown stage $s" >&2; exit 2 ;; esac
done

fuzz_seconds="${MNDQ_FUZZ_SECONDS:-60}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"

# configure DIR CMAKE_ARGS...: a Release build of the project with Ninja in DIR.
configure() {
  local dir="$1"
  shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
}

stage_unit() {
  configure build
  cmake --build build  # nothing to do after deploy/setup.sh
  ctest --test-dir build --output-on-failure -j2
}

# The statistical tests (label "slow") stay in: under ASan they took 12 s here. Left out: the
# "multiprocess" scripts (launch, crash, netns), which start build/bin's binaries, not these,
# and are the longest tests of the normal run.
stage_asan() {
  configure build-asan -DMNDQ_SANITIZE=address,undefined
  cmake --build build-asan
  ctest --test-dir build-asan --output-on-failure -j2 -LE multiprocess
}

# Only what runs threads in one process over the in-process transport: Debian's Cyclone DDS
# is not built with TSan, so its internal synchronization cannot be seen (tests with "Dds"
# in their names are left out). Tests of targets not built here show up as *_NOT_BUILT.
tsan_targets=(mndq_train mndq_train_test transport_test learner_test actor_test checkpoint_test
  worker_pool_test dyna_learner_test)
stage_tsan() {
  configure build-tsan -DMNDQ_SANITIZE=thread
  cmake --build build-tsan --target "${tsan_targets[@]}"
  ctest --test-dir build-tsan --output-on-failure -j2 -E 'Dds|NOT_BUILT' -LE 'slow|multiprocess'
  local out
  out="$(mktemp -d)"
  build-tsan/bin/mndq_train --actors=3 --transport=inproc --map=deploy/maps/scene2_20x20.txt \
    --episodes=300 --eval_episodes=20 --learner_threads=2 --out="$out/run"
  rm -rf "$out"
}

fuzz_targets=(map_fuzzer wire_fuzzer checkpoint_fuzzer)
stage_fuzz() {
  configure build-fuzz -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DMNDQ_FUZZ=ON
  cmake --build build-fuzz --target "${fuzz_targets[@]}"
  export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14
  mkdir -p build-fuzz/artifacts
  local t
  for t in "${fuzz_targets[@]}"; do
    # New inputs go to build-fuzz/corpus/; the committed seeds are only read.
    mkdir -p "build-fuzz/corpus/$t"
    echo "test.sh: fuzzing $t for ${fuzz_seconds} s"
    build-fuzz/bin/"$t" -max_total_time="$fuzz_seconds" -timeout=30 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$t-" \
      "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" 2>"build-fuzz/$t.log" ||
      { tail -60 "build-fuzz/$t.log"; echo "test.sh: $t found a crash (build-fuzz/artifacts/)"; return 1; }
    grep -E '^stat::number_of_executed_units|^Done' "build-fuzz/$t.log" || true
  done
}

total_start=$SECONDS
for s in "${stages[@]}"; do
  start=$SECONDS
  echo "test.sh: stage $s"
  "stage_$s"
  echo "test.sh: stage $s passed in $((SECONDS - start)) s"
done
echo "test.sh: ${stages[*]} passed in $((SECONDS - total_start)) s"
