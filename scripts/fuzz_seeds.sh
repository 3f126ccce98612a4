#!/usr/bin/env bash
# Seed corpora for the fuzz targets, made from files the encoders write (nothing binary is
# committed but testdata/colour_v1.drc, an older encoder's file): small generated surfaces and a cube mesh, coded with the height-field method
# (several flag sets) and Draco's methods, wrapped and compressed as glTF, then split by
# hfdraco_fuzz_seeds into inputs for every target. A few KB per file.
# Usage: scripts/fuzz_seeds.sh BIN_DIR OUT_DIR
#   BIN_DIR: a build's bin/ holding the tools and hfdraco_fuzz_seeds (-DHFDRACO_FUZZ=ON).
#   OUT_DIR: gets decode/ headers/ mask/ tarp/ gltf_expand/ (emptied first).
set -euo pipefail
bin="$(cd "$1" && pwd)"
out="$2"
rm -rf "$out"
mkdir -p "$out/work" "$out/gltf_expand"
work="$out/work"
quiet() { "$@" >/dev/null 2>&1 || { echo "fuzz_seeds: failed: $*" >&2; "$@"; exit 1; }; }

# Point clouds: bumpy spheres of a few hundred to a few thousand points.
for n in 300 1000 3000; do quiet "$bin/hfdraco_make_surface" -n "$n" -o "$work/s$n.ply"; done
# With points off the surface, for the point layer.
quiet "$bin/hfdraco_make_surface" -n 1000 -outliers 60 -o "$work/o1000.ply"
# With colours, for the colour section (coded on the grid).
quiet "$bin/hfdraco_make_surface" -n 1000 -outliers 30 -colors -o "$work/c1000.ply"
# A cube with normals and texture coordinates, for Draco's mesh methods.
cat > "$work/cube.obj" <<'EOF'
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 1 0 0
vn 0 1 0
vn -1 0 0
f 1/1/1 3/3/1 2/2/1
f 1/1/1 4/4/1 3/3/1
f 5/1/2 6/2/2 7/3/2
f 5/1/2 7/3/2 8/4/2
f 1/1/3 2/2/3 6/3/3
f 1/1/3 6/3/3 5/4/3
f 2/1/4 3/2/4 7/3/4
f 2/1/4 7/3/4 6/4/4
f 3/1/5 4/2/5 8/3/5
f 3/1/5 8/3/5 7/4/5
f 4/1/6 1/2/6 5/3/6
f 4/1/6 5/3/6 8/4/6
EOF

enc="$bin/hfdraco_encoder"
hf=(-method heightfield -quiet -threads 1)
quiet "$enc" -i "$work/s300.ply" -o "$work/hf300_bpp2.drc" "${hf[@]}" -bpp 2
quiet "$enc" -i "$work/s300.ply" -o "$work/hf300_all.drc" "${hf[@]}" -all_bitplanes
quiet "$enc" -i "$work/s1000.ply" -o "$work/hf1000_bpp1.drc" "${hf[@]}" -bpp 1
quiet "$enc" -i "$work/s1000.ply" -o "$work/hf1000_zp.drc" "${hf[@]}" -bpp 4 -zero_padding
quiet "$enc" -i "$work/s1000.ply" -o "$work/hf1000_l0.drc" "${hf[@]}" -bpp 3 -levels 0
quiet "$enc" -i "$work/s1000.ply" -o "$work/hf1000_small.drc" "${hf[@]}" -bpp 2 -max_patches 8
quiet "$enc" -i "$work/s3000.ply" -o "$work/hf3000_bpp05.drc" "${hf[@]}" -bpp 0.5
quiet "$enc" -i "$work/o1000.ply" -o "$work/hf1000_layer.drc" "${hf[@]}" -bpp 8
quiet "$enc" -i "$work/c1000.ply" -o "$work/hf1000_colour.drc" "${hf[@]}" -bpp 6
quiet "$enc" -i "$work/c1000.ply" -o "$work/hf1000_colour_stock.drc" "${hf[@]}" -bpp 12 -color_codec draco
quiet "$enc" -i "$work/s1000.ply" -o "$work/kd1000.drc" -method kd_tree
quiet "$enc" -i "$work/s1000.ply" -o "$work/seq1000.drc" -method sequential -cl 0
quiet "$enc" -i "$work/s300.ply" -o "$work/seq300_raw.drc" -method sequential -qp 0
quiet "$enc" -i "$work/cube.obj" -o "$work/cube_eb.drc" -method edgebreaker
quiet "$enc" -i "$work/cube.obj" -o "$work/cube_seq.drc" -method sequential
# A colour section of syntax version 1 (one stream of all planes), which decoders still read.
cp "$(dirname "$0")/../testdata/colour_v1.drc" "$work/hf_colour_v1.drc"
quiet "$bin/hfdraco_fuzz_seeds" "$out" "$work"/*.drc

gltf="$bin/hfdraco_gltf"
quiet "$gltf" compress "$work/s300.ply" "$out/gltf_expand/hf300.glb" -quiet -threads 1
quiet "$gltf" compress "$work/s1000.ply" "$out/gltf_expand/hf1000.gltf" -quiet -threads 1 -bpp 1 -embed_buffers
quiet "$gltf" compress "$work/s300.ply" "$out/gltf_expand/kd300.glb" -method kd_tree -quiet
quiet "$gltf" compress "$work/s300.ply" "$out/gltf_expand/seq300.gltf" -method sequential -quiet -embed_buffers
quiet "$gltf" wrap "$work/s300.ply" "$out/gltf_expand/plain300.glb" -quiet
rm -rf "$work"
for d in "$out"/*/; do echo "fuzz_seeds: $(ls "$d" | wc -l) seeds in $d ($(du -sk "$d" | cut -f1) KB)"; done
