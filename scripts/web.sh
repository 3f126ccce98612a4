#!/usr/bin/env bash
# Builds the browser side into <build>/web: the WebAssembly decoder (hfdraco_decoder.mjs +
# .wasm, from our decoder and Draco 1.5.5's decoder sources), the WebAssembly encoder
# (hfdraco_encoder.mjs + .wasm, single-threaded), the three.js plugin, its worker, the viewer
# (viewer.html) and the glTF-Transform extensions with their CLI config (gltf-transform/), with
# three.js and glTF-Transform from npm in <build>/web/node_modules.
# Usage: scripts/web.sh [build-dir]        (default: build; output in <build-dir>/web)
# Needs the packages of third_party/web-packages.txt (scripts/setup.sh installs them) and, for
# the Draco sources, the Debian source package `draco` (fetched here into <build-dir>/web).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
mkdir -p "$build/web"
out="$(cd "$build/web" && pwd)"
jobs="${HFDRACO_WEB_JOBS:-$(( $(nproc) < 2 ? $(nproc) : 2 ))}"
# Debian's emscripten runs its JavaScript optimizer with the system node, which needs acorn.
export NODE_PATH="/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}"

if ! command -v emcc >/dev/null 2>&1 || [ ! -d /usr/share/nodejs/acorn ]; then
  echo "web: emscripten or node-acorn missing: install the packages of third_party/web-packages.txt" >&2
  exit 1
fi
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)

# --- Draco's sources: the Debian source package of the libdraco we link natively. ---
draco_version="$(dpkg-query -W -f='${Version}' libdraco-dev 2>/dev/null | sed 's/+.*//; s/-.*//')"
draco_version="${draco_version:-1.5.5}"
draco_src="$out/draco-src/draco-$draco_version"
if [ ! -f "$draco_src/src/draco/compression/decode.cc" ]; then
  mkdir -p "$out/draco-src"
  cd "$out/draco-src"
  if ! ls draco_"$draco_version"*.orig.tar.* >/dev/null 2>&1; then
    if ! apt-get source --download-only draco >/dev/null 2>&1; then
      # No deb-src entry yet: add one for bookworm main, as the deb entry (DESIGN.md).
      src_list=/etc/apt/sources.list.d/hfdraco-deb-src.sources
      echo "web: adding $src_list (deb-src for the draco source package)"
      printf '%s\n' 'Types: deb-src' 'URIs: http://deb.debian.org/debian' 'Suites: bookworm' \
        'Components: main' 'Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg' |
        "${sudo_cmd[@]}" tee "$src_list" >/dev/null
      "${sudo_cmd[@]}" apt-get update -qq -o Dir::Etc::sourcelist="$src_list" \
        -o Dir::Etc::sourceparts=- -o APT::Get::List-Cleanup=0
      apt-get source --download-only draco 2>&1 >/dev/null | grep -v "^W: Download is performed unsandboxed" || true
    fi
  fi
  tarball="$(ls draco_"$draco_version"*.orig.tar.* 2>/dev/null | head -n1)"
  if [ -z "$tarball" ]; then
    echo "web: the Debian source package draco $draco_version could not be fetched" >&2
    exit 1
  fi
  rm -rf "$draco_src.tmp" && mkdir -p "$draco_src.tmp"
  tar xf "$tarball" -C "$draco_src.tmp" --strip-components=1 --wildcards '*/src/draco/*'
  grep -q "kDracoVersion\[\] = \"$draco_version\"" "$draco_src.tmp/src/draco/core/draco_version.h" || {
    echo "web: $tarball is not Draco $draco_version" >&2; exit 1; }
  rm -rf "$draco_src" && mv "$draco_src.tmp" "$draco_src"
  cd "$root"
fi

# --- three.js, glTF-Transform (and playwright-core for the Chromium test), pinned in web/package.json. ---
if ! cmp -s "$root/web/package.json" "$out/package.json" || [ ! -f "$out/node_modules/three/package.json" ]; then
  cp "$root/web/package.json" "$out/package.json"
  echo "web: npm install into $out/node_modules"
  if ! timeout 300 npm install --prefix "$out" --no-audit --no-fund --no-package-lock \
      --loglevel=error --fetch-retries=1 --fetch-timeout=30000; then
    rm -f "$out/package.json"
    echo "web: warning: npm install failed; the plugin and the viewer need three.js in $out/node_modules" >&2
  fi
fi

# --- The WebAssembly decoder and encoder. ---
emcmake cmake -S "$root/web/wasm" -B "$out/wasm-build" -DDRACO_SOURCE_DIR="$draco_src" \
  -DCMAKE_BUILD_TYPE= >/dev/null
cmake --build "$out/wasm-build" -j"$jobs"
for part in decoder encoder; do
  cat "$out/wasm-build/hfdraco_$part.js" "$root/web/wasm/${part}_module.js" > "$out/hfdraco_$part.mjs"
  cp "$out/wasm-build/hfdraco_$part.wasm" "$out/hfdraco_$part.wasm"
done

# --- Plugin, worker and viewer. ---
cp "$root"/web/src/*.js "$out/" 2>/dev/null || true
cp "$root/web/viewer.html" "$out/viewer.html"
# --- glTF-Transform extensions and CLI config (import @gltf-transform from ../node_modules). ---
mkdir -p "$out/gltf-transform"
cp "$root"/web/gltf-transform/*.mjs "$out/gltf-transform/"

gz() { gzip -9 -c "$1" | wc -c; }
echo "web: built $out/hfdraco_decoder.mjs ($(stat -c %s "$out/hfdraco_decoder.mjs") bytes," \
  "$(gz "$out/hfdraco_decoder.mjs") gzipped) + hfdraco_decoder.wasm" \
  "($(stat -c %s "$out/hfdraco_decoder.wasm") bytes, $(gz "$out/hfdraco_decoder.wasm") gzipped)," \
  "hfdraco_encoder.mjs + .wasm ($(stat -c %s "$out/hfdraco_encoder.wasm") bytes," \
  "$(gz "$out/hfdraco_encoder.wasm") gzipped), viewer.html, gltf-transform/"
