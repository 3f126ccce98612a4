#!/usr/bin/env bash
# Installs the Debian packages the project needs (those not yet installed) and builds it.
# Usage: scripts/setup.sh [build-dir] [extra cmake args...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
shift || true

# Packages: third_party/debian-packages.txt (+ any given in HFDRACO_EXTRA_PACKAGES).
# shellcheck disable=SC2086
"$root/scripts/install_packages.sh" ${HFDRACO_EXTRA_PACKAGES:-}
# The web build's packages (third_party/web-packages.txt: emscripten, node-acorn, chromium), for
# scripts/web.sh and its tests; HFDRACO_NO_WEB=1 leaves them out.
if [ "${HFDRACO_NO_WEB:-0}" != 1 ]; then
  mapfile -t web_packages < <(grep -v '^\s*#' "$root/third_party/web-packages.txt" | grep -v '^\s*$')
  "$root/scripts/install_packages.sh" "${web_packages[@]}"
fi

# Khronos glTF-Validator for the glTF tests: npm package, pinned, into <build>/node (where
# tests/test_gltf_tool.cc looks). Without npm or network the validator checks are skipped.
validator_version=2.0.0-dev.3.10
validator_json="$build/node/node_modules/gltf-validator/package.json"
if ! grep -qs "\"version\": *\"$validator_version\"" "$validator_json"; then
  if command -v npm >/dev/null 2>&1; then
    mkdir -p "$build/node"
    echo "setup: installing gltf-validator@$validator_version into $build/node"
    if ! timeout 300 npm install --prefix "$build/node" --no-save --no-audit --no-fund \
        --loglevel=error --fetch-retries=1 --fetch-timeout=30000 \
        "gltf-validator@$validator_version"; then
      echo "setup: warning: could not install gltf-validator; the glTF validator checks will be skipped"
    fi
  else
    echo "setup: warning: npm not found; the glTF validator checks will be skipped"
  fi
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j"$(nproc)"
