find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test helpers: generated surfaces, temporary files, running the tools.
add_library(hfdraco_testutil STATIC
  util/surfaces.cc
  util/test_env.cc
)
target_include_directories(hfdraco_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hfdraco_testutil PUBLIC hfcore GTest::gtest)
target_compile_definitions(hfdraco_testutil PUBLIC
  HFDRACO_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  HFDRACO_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/testdata"
  HFDRACO_MODELS_DIR="${PROJECT_SOURCE_DIR}/../shared/models")
hfdraco_target_defaults(hfdraco_testutil)

# hfdraco_add_test(<name> <sources...> [LIBS <libs...>])
function(hfdraco_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE hfdraco_testutil GTest::gtest_main ${T_LIBS})
  hfdraco_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

hfdraco_add_test(test_neighbours test_neighbours.cc)
hfdraco_add_test(test_parallel test_parallel.cc)
hfdraco_add_test(test_syntax test_syntax.cc)
# Coding stages: arithmetic coder, masks, wavelet, tarp, rate allocation.
hfdraco_add_test(test_arithmetic_coder test_arithmetic_coder.cc)
hfdraco_add_test(test_mask_coder test_mask_coder.cc)
hfdraco_add_test(test_wavelet test_wavelet.cc)
hfdraco_add_test(test_tarp test_tarp.cc)
hfdraco_add_test(test_rate_allocation test_rate_allocation.cc)
hfdraco_add_test(test_point_layer test_point_layer.cc)
hfdraco_add_test(test_wavelet_levels test_wavelet_levels.cc)

# Tool parity with draco_encoder/draco_decoder and bad input to the tools (they run the tools).
hfdraco_add_test(test_stock_parity test_stock_parity.cc util/draco_fixtures.cc LIBS hfdraco)
hfdraco_add_test(test_tools_bad_input test_tools_bad_input.cc util/draco_fixtures.cc LIBS hfdraco)
if(TARGET hfdraco_encoder AND TARGET hfdraco_decoder)
  add_dependencies(test_stock_parity hfdraco_encoder hfdraco_decoder)
  add_dependencies(test_tools_bad_input hfdraco_encoder hfdraco_decoder)
endif()

# MLS projection operator and the geometry metrics (test_metrics also runs hfdraco_metrics).
hfdraco_add_test(test_mls test_mls.cc)
hfdraco_add_test(test_metrics test_metrics.cc LIBS hfdraco)
if(TARGET hfdraco_metrics)
  add_dependencies(test_metrics hfdraco_metrics)
endif()
# Exact point-to-mesh distance and the e_mesh figures (also runs hfdraco_metrics and _bench).
hfdraco_add_test(test_mesh_distance test_mesh_distance.cc)
if(TARGET hfdraco_metrics AND TARGET hfdraco_bench AND TARGET hfdraco_encoder)
  add_dependencies(test_mesh_distance hfdraco_metrics hfdraco_bench hfdraco_encoder)
endif()

# Height-field geometry pipeline: miniball, rectangle, orientation, partition, parameterization,
# patch data model, resampling and the whole builder on generated surfaces.
hfdraco_add_test(test_miniball test_miniball.cc)
hfdraco_add_test(test_rectangle test_rectangle.cc)
hfdraco_add_test(test_orientation test_orientation.cc)
hfdraco_add_test(test_partition test_partition.cc)
hfdraco_add_test(test_parameterization test_parameterization.cc)
hfdraco_add_test(test_patch test_patch.cc)
hfdraco_add_test(test_derived_normals test_derived_normals.cc)
hfdraco_add_test(test_resampling test_resampling.cc)
hfdraco_add_test(test_height_fields_models test_height_fields_models.cc LIBS hfdraco)

# glTF pipeline: compress / expand point-cloud primitives, pass-through, bad input.
hfdraco_add_test(test_gltf test_gltf.cc util/gltf_fixtures.cc util/draco_fixtures.cc
                 LIBS hfdraco_gltf_pipeline)
# hfdraco_gltf and the Khronos glTF-Validator (npm gltf-validator in <build>/node, installed by
# scripts/setup.sh; its checks skip with a message where it is missing).
hfdraco_add_test(test_gltf_tool test_gltf_tool.cc util/gltf_fixtures.cc util/draco_fixtures.cc
                 LIBS hfdraco_gltf_pipeline)
target_compile_definitions(test_gltf_tool PRIVATE
  HFDRACO_NODE_DIR="${CMAKE_BINARY_DIR}/node"
  HFDRACO_GLTF_VALIDATE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/util/validate_gltf.js")
if(TARGET hfdraco_gltf AND TARGET hfdraco_encoder)
  add_dependencies(test_gltf_tool hfdraco_gltf hfdraco_encoder)
endif()
# LAS input: the reader on generated files, the tools on a generated LAS, the Autzen survey.
hfdraco_add_test(test_las_reader test_las_reader.cc LIBS hfdraco)
if(TARGET hfdraco_encoder AND TARGET hfdraco_decoder AND TARGET hfdraco_gltf AND TARGET hfdraco_bench)
  add_dependencies(test_las_reader hfdraco_encoder hfdraco_decoder hfdraco_gltf hfdraco_bench)
endif()
# hfdraco_bench -scaling (issue 12): cost per point on generated surfaces, tiny sizes.
hfdraco_add_test(test_bench_scaling test_bench_scaling.cc)
if(TARGET hfdraco_bench)
  add_dependencies(test_bench_scaling hfdraco_bench)
endif()
hfdraco_add_test(test_heightfield_codec test_heightfield_codec.cc util/draco_fixtures.cc LIBS hfdraco)
hfdraco_add_test(test_colour_coding test_colour_coding.cc util/draco_fixtures.cc LIBS hfdraco)
hfdraco_add_test(test_heightfield_tools test_heightfield_tools.cc util/draco_fixtures.cc LIBS hfdraco)
add_dependencies(test_heightfield_tools hfdraco_encoder hfdraco_decoder hfdraco_metrics
                 hfdraco_bench hfdraco_make_surface)
# Progress (issue 12): the tools' progress printer and the encoder's progress callback.
if(TARGET hfdraco_tool_progress)
  hfdraco_add_test(test_progress test_progress.cc util/draco_fixtures.cc
                   LIBS hfdraco hfdraco_tool_progress)
  add_dependencies(test_progress hfdraco_encoder hfdraco_gltf hfdraco_bench)
endif()

# cmake --install + find_package(hfdraco) from a project outside the tree (not in the sanitizer
# build: its static libraries would need the consumer built with the sanitizers too).
if(NOT HFDRACO_SANITIZE)
  add_test(NAME InstallAndFindPackage
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(InstallAndFindPackage PROPERTIES TIMEOUT 300)
endif()

# Hardening (issue 6): degenerate encoder input; caps, truncation and crafted files; identical
# bytes across runs of the tools; every fuzz finding (testdata/regressions/) replayed.
hfdraco_add_test(test_hardening_encoder test_hardening_encoder.cc util/draco_fixtures.cc
                 LIBS hfdraco)
hfdraco_add_test(test_hardening_limits test_hardening_limits.cc util/draco_fixtures.cc
                 LIBS hfdraco)
hfdraco_add_test(test_hardening_determinism test_hardening_determinism.cc)
if(TARGET hfdraco_encoder AND TARGET hfdraco_gltf AND TARGET hfdraco_make_surface)
  add_dependencies(test_hardening_determinism hfdraco_encoder hfdraco_gltf hfdraco_make_surface)
endif()
hfdraco_add_test(test_hardening_regressions test_hardening_regressions.cc
                 LIBS hfdraco_fuzz_harness)

# C API and Python module (issue 15): the C API from plain C and its installed package; the
# module's pytest files under Debian's python3.
add_subdirectory(capi)
add_subdirectory(python)

# Browser side (WebAssembly decoder in Node, viewer in headless Chromium): web/web_tests.cmake.
include(${PROJECT_SOURCE_DIR}/web/web_tests.cmake)

# The tiler: tileset structure, decoding, union against the input, thread independence, budget
# and bad input (runs hfdraco_tiles on a generated terrain of 62,500 points).
hfdraco_add_test(test_tiles test_tiles.cc LIBS hfdraco_tiler)
target_compile_definitions(test_tiles PRIVATE
  HFDRACO_NODE_DIR="${CMAKE_BINARY_DIR}/node"
  HFDRACO_GLTF_VALIDATE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/util/validate_gltf.js")
if(TARGET hfdraco_tiles)
  add_dependencies(test_tiles hfdraco_tiles)
endif()
