# Command-line programs; binaries go to <build>/bin.
function(hfdraco_add_tool name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hfdraco)
  hfdraco_target_defaults(${name})
endfunction()

# Progress on stderr (one rewritten line on a terminal, plain lines in logs); tests use it too.
add_library(hfdraco_tool_progress STATIC progress_line.cc)
target_include_directories(hfdraco_tool_progress PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hfdraco_tool_progress PUBLIC hfdraco)
hfdraco_target_defaults(hfdraco_tool_progress)

# draco_encoder / draco_decoder parity tools with -method and the decode dispatch.
hfdraco_add_tool(hfdraco_encoder hfdraco_encoder.cc heightfield_flags.cc)
target_link_libraries(hfdraco_encoder PRIVATE hfdraco_tool_progress)
hfdraco_add_tool(hfdraco_decoder hfdraco_decoder.cc heightfield_flags.cc)

# Geometry error (paper E_rms, MPEG D1/D2, Hausdorff) of a decoded file against the original.
hfdraco_add_tool(hfdraco_metrics hfdraco_metrics.cc)

# Coding-stage figures on a synthetic patch (mask bits, SA-DWT vs zero-padding R-D, speeds).
add_executable(hfcoding_bench hfcoding_bench.cc)
target_link_libraries(hfcoding_bench PRIVATE hfcore)
hfdraco_target_defaults(hfcoding_bench)

# Codec configurations on one model in one process: table, CSV and SVG rate-distortion plot;
# -scaling: cost per point on generated surfaces of growing size.
hfdraco_add_tool(hfdraco_bench hfdraco_bench.cc bench_report.cc bench_scaling.cc bumpy_sphere.cc)
target_link_libraries(hfdraco_bench PRIVATE hfdraco_tool_progress)

# glTF pipeline: compress / expand the point-cloud primitives of .gltf/.glb assets.
hfdraco_add_tool(hfdraco_gltf hfdraco_gltf.cc heightfield_flags.cc)
target_link_libraries(hfdraco_gltf PRIVATE hfdraco_gltf_pipeline hfdraco_tool_progress)

# A generated test surface for the README's main job when the default model cannot be fetched.
hfdraco_add_tool(hfdraco_make_surface hfdraco_make_surface.cc bumpy_sphere.cc)

# 3D Tiles 1.1 tileset of height-field glb tiles from a PLY/LAS streamed within a memory budget.
hfdraco_add_tool(hfdraco_tiles hfdraco_tiles.cc heightfield_flags.cc)
target_link_libraries(hfdraco_tiles PRIVATE hfdraco_tiler)

install(TARGETS hfdraco_encoder hfdraco_decoder hfdraco_metrics hfdraco_bench hfdraco_gltf
                hfdraco_tiles
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
