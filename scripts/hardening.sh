#!/usr/bin/env bash
# CI hardening step (after scripts/test.sh): the whole test suite once under AddressSanitizer +
# UndefinedBehaviorSanitizer, then every libFuzzer target for a bounded time from seeds made by
# the encoders. Any finding fails: a failing test, a sanitizer report from any process (also
# from tools the tests run and whose exit code a test tolerates), a fuzzer crash, leak, OOM or
# timeout. Installs clang-14 / libclang-rt-14-dev if missing.
# Usage: scripts/hardening.sh   (HFDRACO_FUZZ_SECONDS per target, default 60)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
sanitize="${HFDRACO_SANITIZE_BUILD_DIR:-$root/build-sanitize}"
fuzz="${HFDRACO_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${HFDRACO_FUZZ_SECONDS:-60}"
jobs="$(nproc)"

# The project's packages plus clang with its sanitizer and libFuzzer runtimes, and
# llvm-symbolizer for readable reports.
"$root/scripts/install_packages.sh" clang-14 libclang-rt-14-dev llvm-14
export CC=clang-14 CXX=clang++-14
[ -x /usr/bin/llvm-symbolizer-14 ] && export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14

# Both builds: RelWithDebInfo (about 10x faster than Debug under the sanitizers), with line
# tables only: reports still name function, file and line, and the build takes ~20 % less time
# (measured: 251 s against 308 s for the sanitized build on 2 cores) and a third of the disk.
build_type=(-DCMAKE_BUILD_TYPE=RelWithDebInfo
            "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG")

# 1. The test suite under ASan + UBSan. Reports go to files as well, so that none can hide
# behind an exit code. The tests on the real models (../shared/models) are skipped here: they
# run the code paths of the generated-surface tests on larger inputs, cost ~20x their plain
# time under the sanitizers (Eigen's small products are not inlined) and ran in scripts/test.sh.
start=$SECONDS
cmake -S "$root" -B "$sanitize" "${build_type[@]}" -DHFDRACO_SANITIZE=ON >/dev/null
cmake --build "$sanitize" -j"$jobs"
reports="$sanitize/sanitizer-reports"
rm -rf "$reports" && mkdir -p "$reports"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$reports/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan"
status=0
# Also left to scripts/test.sh: the whole-encode tests that took a minute or more each under the
# sanitizers (about half of this step's 29 minutes, CI of 6d5f007) and only repeat, on more
# rates, densities or thread counts, the code paths of the smaller encodes that do run here.
# The robustness tests (huge and tiny coordinates, duplicates, truncation, resource caps) run
# here whatever their time: overflows and bad reads are what this step is for.
heavy=(
  HeightFieldCodec.MeetsTheRateTargetAndErrorFallsWithRate
  HeightFieldCodec.LowRatesAreMetWithSparserGrids
  HeightFieldCodec.OutputIsDeterministicForAnyThreadCount
  HeightFieldCodec.DecodeIsTheSameForEveryThreadCount
  HeightFieldCodec.UnreachableTargetWritesAndNamesTheSmallestFile
  HeightFieldCodecMesh.PointsMetricUsesTheFaces
  HeightFieldCodecBorders.HoleAndRaggedBorderStayOpen
  HeightFieldPointLayer.PointsOffTheSurfaceGoToTheLayer
  HeightFieldTools.EncodeDecodeMeasure
  HeightFieldTools.QualityTargetIsReported
  HeightFieldTools.TruncatedFileFailsWithAMessage
  HeightFieldTools.StockDracoDecoderRefusesCleanly
  HeightFieldAttributes.NormalsAndColoursReachTheDecodedPoints
  Determinism.SameBytesAcrossRunsAndThreadCounts
  Determinism.DifferentFlagsGiveDifferentFiles
  ProgressTools.BenchPrintsALinePerConfigurationUnlessQuiet
  TilesTest.SameBytesForOneAndTwoThreads
  TilesTest.UnionOfLeavesIsCloseToTheInput
  TilesBudget.PeakMemoryStaysWithinTheBudget
)
skip="^($(IFS='|'; echo "${heavy[*]}"))\$"
HFDRACO_MODELS_DIR="" ctest --test-dir "$sanitize" --output-on-failure -j"$jobs" -E "$skip" ||
  status=1
if compgen -G "$reports/*" >/dev/null; then
  echo "hardening: sanitizer reports:"
  for f in "$reports"/*; do echo "---- $f"; head -60 "$f"; done
  status=1
fi
echo "hardening: sanitized build and tests: $((SECONDS - start)) s"
unset ASAN_OPTIONS UBSAN_OPTIONS
((status == 0)) || exit 1

# 2. The fuzz targets: our libraries with libFuzzer's coverage instrumentation (libdraco.so is
# Debian's, not instrumented), seeds from the sanitized build's tools.
start=$SECONDS
cmake -S "$root" -B "$fuzz" "${build_type[@]}" -DHFDRACO_FUZZ=ON \
  -DHFDRACO_BUILD_TESTS=OFF -DHFDRACO_BUILD_TOOLS=OFF >/dev/null
cmake --build "$fuzz" -j"$jobs" --target fuzz_decode fuzz_headers fuzz_mask fuzz_tarp fuzz_gltf_expand
"$root/scripts/fuzz_seeds.sh" "$sanitize/bin" "$fuzz/seeds"
echo "hardening: fuzz build and seeds: $((SECONDS - start)) s"
start=$SECONDS
rm -rf "$fuzz/run"
"$root/scripts/fuzz.sh" "$fuzz/bin" "$fuzz/seeds" "$fuzz/run" "$seconds" || status=1
echo "hardening: fuzzing: $((SECONDS - start)) s"
exit "$status"
