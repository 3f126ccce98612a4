#!/usr/bin/env bash
# README quick start, command 2: install what is missing, build from scratch, run every test.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${HFDRACO_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh" "$build"
# The browser side (<build>/web: WebAssembly decoder, plugin, viewer) where emscripten is installed.
if command -v emcc >/dev/null 2>&1; then "$root/scripts/web.sh" "$build"; fi
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
