# hfcore: the height-field codec itself. Eigen, nanoflann and the standard library only (no Draco).
add_library(hfcore STATIC
  types.cc
  parallel.cc
  heap.cc
  metrics.cc
  colour_metrics.cc
  colour_space.cc
  mesh_distance.cc
  encoder.cc
  decoder.cc
  colour_encoder.cc
  colour_decoder.cc
  point_layer.cc
  # geometry/: neighbours, normals, MLS, partition, parameterization, resampling
  geometry/neighbours.cc
  geometry/normals.cc
  geometry/mls.cc
  geometry/knn_graph.cc
  geometry/orientation.cc
  geometry/miniball.cc
  geometry/partition.cc
  geometry/rectangle.cc
  geometry/parameterization.cc
  geometry/resampling.cc
  geometry/colour_resampling.cc
  geometry/height_field_builder.cc
  geometry/unique_points.cc
  geometry/derived_normals.cc
  patch.cc
  # coding/: arithmetic coder, masks, wavelet, tarp, syntax, rate allocation
  coding/bit_io.cc
  coding/syntax.cc
  coding/arithmetic_encoder.cc
  coding/arithmetic_decoder.cc
  coding/mask_encoder.cc
  coding/mask_decoder.cc
  coding/wavelet.cc
  coding/tarp_encoder.cc
  coding/tarp_decoder.cc
  coding/tarp_interleave.cc
  coding/rate_allocation.cc
  coding/point_layer_encoder.cc
  coding/point_layer_decoder.cc
  coding/layer_colours.cc
  coding/layer_colour_encoder.cc
  coding/layer_colour_decoder.cc
)
target_include_directories(hfcore PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(hfcore PUBLIC Eigen3::Eigen Threads::Threads
                             PRIVATE $<BUILD_INTERFACE:hfdraco_nanoflann>)
# Scalar Eigen everywhere: SSE packets sum small vectors in another order than scalar code, so
# the native encoder (SSE2) and the WebAssembly one (no SIMD) took a few different decisions
# with input normals (web/tests/node_encoder_test.mjs). PUBLIC: every translation unit that
# shares Eigen types with hfcore must agree on it (alignment). No measurable cost (dragon_res2
# at 2 bpp: 3.46 s against 3.46-3.58 s CPU).
target_compile_definitions(hfcore PUBLIC EIGEN_DONT_VECTORIZE)
hfdraco_target_defaults(hfcore)
