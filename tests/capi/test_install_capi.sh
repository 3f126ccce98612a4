#!/usr/bin/env bash
# cmake --install into a scratch prefix; build tests/capi/install_consumer (C, find_package(hfdraco),
# hfdraco::hfdraco_c) against it and run it; then import the installed Python package with the
# given Python (if it has numpy) and check that it loads the installed libhfdraco_c.so.0.
# Usage: test_install_capi.sh BUILD_DIR CONSUMER_SOURCE_DIR [PYTHON]
set -euo pipefail
build="$1"
consumer_source="$2"
python="${3:-}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build" --prefix "$scratch/prefix" > /dev/null
test -f "$scratch/prefix/include/hfdraco/hfdraco_c.h"
cmake -S "$consumer_source" -B "$scratch/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$scratch/prefix" > /dev/null
cmake --build "$scratch/consumer" > /dev/null
installed_lib="$(find "$scratch/prefix" -name 'libhfdraco_c.so.0' -print -quit)"
if [ -z "$installed_lib" ]; then echo "test_install_capi: no libhfdraco_c.so.0 installed" >&2; exit 1; fi
libdir="$(dirname "$installed_lib")"
LD_LIBRARY_PATH="$libdir" "$scratch/consumer/consumer"
# The executable must use the installed library, not the build tree's.
# (ldd's output is captured first: under pipefail, grep -q quitting early can SIGPIPE ldd.)
resolved="$(LD_LIBRARY_PATH="$libdir" ldd "$scratch/consumer/consumer")"
if ! grep -q "$scratch/prefix/.*libhfdraco_c.so.0" <<< "$resolved"; then
  echo "test_install_capi: consumer does not load the installed libhfdraco_c.so.0:" >&2
  echo "$resolved" >&2
  exit 1
fi

if [ -z "$python" ] || ! "$python" -c "import numpy" 2>/dev/null; then
  echo "test_install_capi: C consumer passed; Python check skipped (no $python with numpy)"
  exit 0
fi
site="$(find "$scratch/prefix" -type d -name hfdraco -path '*dist-packages*' -print -quit)"
if [ -z "$site" ] || [ ! -f "$site/_libpath.py" ] || [ -e "$site/libhfdraco_c.so" ]; then
  echo "test_install_capi: installed Python package missing, without _libpath.py, or with its own library copy: '$site'" >&2
  exit 1
fi
(cd "$scratch" && PYTHONPATH="$(dirname "$site")" PYTHONDONTWRITEBYTECODE=1 "$python" -c "
import hfdraco, hfdraco._capi as c, numpy as np, sys
assert c.lib._name.startswith(sys.argv[1]), c.lib._name
g = np.stack(np.meshgrid(np.arange(30.0), np.arange(30.0)), -1).reshape(-1, 2)
pts = np.c_[g, 0.05 * (np.arange(900) % 7)]
cloud = hfdraco.decode(hfdraco.encode(pts))
assert cloud.method == 'heightfield' and len(cloud) > 0
print('test_install_capi: installed Python package OK:', c.lib._name, len(cloud), 'points')
" "$scratch/prefix")
