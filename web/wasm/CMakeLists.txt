# The WebAssembly decoder, built by scripts/web.sh with Debian's emscripten (emcmake):
#   our decoder (hfcore's decoding stages, draco_ext's dispatch and height-field decoder)
#   + Draco 1.5.5's own decoder sources from the Debian source package (DRACO_SOURCE_DIR,
#   fetched by web.sh into the build folder, never committed).
# Output: hfdraco_decoder.js + hfdraco_decoder.wasm; web.sh appends decoder_module.js
# to make the ES module build/web/hfdraco_decoder.mjs.
cmake_minimum_required(VERSION 3.25)
project(hfdraco_wasm LANGUAGES CXX)

if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "configure with emcmake (scripts/web.sh)")
endif()
set(DRACO_SOURCE_DIR "" CACHE PATH "Draco 1.5.5 source tree (the folder holding src/draco)")
if(NOT EXISTS "${DRACO_SOURCE_DIR}/src/draco/compression/decode.cc")
  message(FATAL_ERROR "DRACO_SOURCE_DIR=${DRACO_SOURCE_DIR} is not a Draco source tree")
endif()
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 NO_CMAKE_FIND_ROOT_PATH
          REQUIRED)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(HFDRACO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(hf "${HFDRACO_ROOT}/src/hfcore")
set(ext "${HFDRACO_ROOT}/src/draco_ext")
set(dr "${DRACO_SOURCE_DIR}/src/draco")

# Only the decoding side of our codec.
set(HFDRACO_DECODER_SOURCES
  ${hf}/types.cc
  ${hf}/patch.cc
  ${hf}/parallel.cc
  ${hf}/heap.cc
  ${hf}/decoder.cc
  ${hf}/colour_decoder.cc
  ${hf}/colour_space.cc
  ${hf}/coding/bit_io.cc
  ${hf}/coding/syntax.cc
  ${hf}/coding/arithmetic_decoder.cc
  ${hf}/coding/mask_decoder.cc
  ${hf}/coding/wavelet.cc
  ${hf}/coding/tarp_decoder.cc
  ${hf}/coding/tarp_interleave.cc
  ${hf}/coding/point_layer_decoder.cc
  ${hf}/coding/layer_colours.cc
  ${hf}/coding/layer_colour_decoder.cc
  # Derived normals (a layer point's from its nearest patch points): the k-d tree too.
  ${hf}/geometry/neighbours.cc
  ${hf}/geometry/normals.cc
  ${hf}/geometry/derived_normals.cc
  ${ext}/status_convert.cc
  ${ext}/decode.cc
  ${ext}/heightfield_decoder.cc
  ${ext}/heightfield_point_cloud_decoder.cc
  ${ext}/heightfield_attributes_decoder.cc
)

# Draco's decoder (the list of its own emscripten decoder build, CMakeLists.txt
# draco_js_dec_sources and dependencies, without the IDL glue and the mesh tools a decoder
# does not call).
set(DRACO_DECODER_SOURCES
  ${dr}/attributes/attribute_octahedron_transform.cc
  ${dr}/attributes/attribute_quantization_transform.cc
  ${dr}/attributes/attribute_transform.cc
  ${dr}/attributes/geometry_attribute.cc
  ${dr}/attributes/point_attribute.cc
  ${dr}/compression/attributes/attributes_decoder.cc
  ${dr}/compression/attributes/kd_tree_attributes_decoder.cc
  ${dr}/compression/attributes/sequential_attribute_decoder.cc
  ${dr}/compression/attributes/sequential_attribute_decoders_controller.cc
  ${dr}/compression/attributes/sequential_integer_attribute_decoder.cc
  ${dr}/compression/attributes/sequential_normal_attribute_decoder.cc
  ${dr}/compression/attributes/sequential_quantization_attribute_decoder.cc
  ${dr}/compression/bit_coders/adaptive_rans_bit_decoder.cc
  ${dr}/compression/bit_coders/direct_bit_decoder.cc
  ${dr}/compression/bit_coders/rans_bit_decoder.cc
  ${dr}/compression/bit_coders/symbol_bit_decoder.cc
  ${dr}/compression/decode.cc
  ${dr}/compression/entropy/symbol_decoding.cc
  ${dr}/compression/mesh/mesh_decoder.cc
  ${dr}/compression/mesh/mesh_edgebreaker_decoder.cc
  ${dr}/compression/mesh/mesh_edgebreaker_decoder_impl.cc
  ${dr}/compression/mesh/mesh_sequential_decoder.cc
  ${dr}/compression/point_cloud/point_cloud_decoder.cc
  ${dr}/compression/point_cloud/point_cloud_kd_tree_decoder.cc
  ${dr}/compression/point_cloud/point_cloud_sequential_decoder.cc
  ${dr}/compression/point_cloud/algorithms/dynamic_integer_points_kd_tree_decoder.cc
  ${dr}/compression/point_cloud/algorithms/float_points_tree_decoder.cc
  ${dr}/core/bit_utils.cc
  ${dr}/core/bounding_box.cc
  ${dr}/core/data_buffer.cc
  ${dr}/core/decoder_buffer.cc
  ${dr}/core/divide.cc
  ${dr}/core/draco_types.cc
  ${dr}/core/options.cc
  ${dr}/core/quantization_utils.cc
  ${dr}/mesh/corner_table.cc
  ${dr}/mesh/mesh.cc
  ${dr}/mesh/mesh_attribute_corner_table.cc
  ${dr}/mesh/mesh_misc_functions.cc
  ${dr}/metadata/geometry_metadata.cc
  ${dr}/metadata/metadata.cc
  ${dr}/metadata/metadata_decoder.cc
  ${dr}/point_cloud/point_cloud.cc
)

# draco_features.h as Debian's libdraco has it, without the transcoder (glTF, materials,
# textures: nothing a decoder of .drc needs). Every translation unit here sees the same
# header, so the classes have one layout.
set(features_dir "${CMAKE_CURRENT_BINARY_DIR}/include/draco")
file(WRITE "${features_dir}/draco_features.h.new" [=[
#ifndef DRACO_FEATURES_H_
#define DRACO_FEATURES_H_
#define DRACO_POINT_CLOUD_COMPRESSION_SUPPORTED
#define DRACO_MESH_COMPRESSION_SUPPORTED
#define DRACO_NORMAL_ENCODING_SUPPORTED
#define DRACO_STANDARD_EDGEBREAKER_SUPPORTED
#define DRACO_PREDICTIVE_EDGEBREAKER_SUPPORTED
#define DRACO_BACKWARDS_COMPATIBILITY_SUPPORTED
#endif
]=])
configure_file("${features_dir}/draco_features.h.new" "${features_dir}/draco_features.h" COPYONLY)

# -O3 throughout: measured on dragon at 2 bpp (Node 20), -Oz decodes 2.3x slower than native
# (kd-tree files 4x) for a .wasm of 85 KB gzipped; -O3 decodes as fast as native for 109 KB.
# -fwasm-exceptions: native WebAssembly exceptions, so that a failed allocation inside Draco
# becomes the same error as natively (decode.cc catches std::bad_alloc) instead of an abort,
# with no JavaScript exception glue. -ffp-contract=off as in the native build (bit-identical
# positions).
set(HFDRACO_WASM_OPT -O3 CACHE STRING "optimisation level of the WebAssembly build (compile and link)")
set(common_flags -fwasm-exceptions -ffp-contract=off ${HFDRACO_WASM_OPT})
# nanoflann is a single header in /usr/include, which must not be on the include path of
# emscripten (glibc's headers are there): a copy of it alone.
find_file(NANOFLANN_HEADER nanoflann.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
configure_file("${NANOFLANN_HEADER}" "${CMAKE_CURRENT_BINARY_DIR}/nanoflann/nanoflann.hpp" COPYONLY)
# The sources both modules need, compiled once.
add_library(hfdraco_wasm_shared OBJECT ${HFDRACO_DECODER_SOURCES} ${DRACO_DECODER_SOURCES})
function(hfdraco_wasm_target target)
  target_include_directories(${target} PRIVATE
    "${CMAKE_CURRENT_BINARY_DIR}/include" "${HFDRACO_ROOT}/src" "${HFDRACO_ROOT}/include")
  # Draco as a system include: its headers warn under clang 14 (not ours to fix).
  target_include_directories(${target} SYSTEM PRIVATE "${DRACO_SOURCE_DIR}/src")
  target_include_directories(${target} SYSTEM PRIVATE "${EIGEN3_INCLUDE_DIR}")
  target_compile_definitions(${target} PRIVATE EIGEN_MPL2_ONLY EIGEN_DONT_VECTORIZE NDEBUG)
  target_compile_options(${target} PRIVATE ${common_flags})
endfunction()
hfdraco_wasm_target(hfdraco_wasm_shared)
target_include_directories(hfdraco_wasm_shared SYSTEM PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/nanoflann")
# Draco 1.5.5 derives its iterators from std::iterator, deprecated in C++17.
set_source_files_properties(${DRACO_DECODER_SOURCES} PROPERTIES COMPILE_OPTIONS
                            "-Wno-deprecated-declarations")

add_executable(hfdraco_decoder_core
  ${CMAKE_CURRENT_SOURCE_DIR}/hfdraco_wasm.cc $<TARGET_OBJECTS:hfdraco_wasm_shared>)
hfdraco_wasm_target(hfdraco_decoder_core)
set_target_properties(hfdraco_decoder_core PROPERTIES OUTPUT_NAME hfdraco_decoder SUFFIX ".js")
target_link_options(hfdraco_decoder_core PRIVATE
  ${common_flags}
  -sMODULARIZE=1 -sEXPORT_NAME=HfdracoDecoderCore -sENVIRONMENT=web,worker
  -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2GB -sABORTING_MALLOC=0
  -sFILESYSTEM=0 -sDYNAMIC_EXECUTION=0 -sTEXTDECODER=2
  "-sEXPORTED_FUNCTIONS=_malloc,_free,_hfd_decode,_hfd_free,_hfd_error,_hfd_method,_hfd_num_points,_hfd_num_faces,_hfd_indices,_hfd_num_arrays,_hfd_array_field,_hfd_array_data,_hfd_heap_in_use"
  "-sEXPORTED_RUNTIME_METHODS=[]"
  "SHELL:--post-js ${CMAKE_CURRENT_SOURCE_DIR}/decoder_api.js")
set_property(TARGET hfdraco_decoder_core APPEND PROPERTY LINK_DEPENDS
             "${CMAKE_CURRENT_SOURCE_DIR}/decoder_api.js")

# ---- The encoder (issue 14): hfdraco::EncodeHeightField, single-threaded (threads = 1; the
# output does not depend on the thread count), in its own module so that a page that only
# views files does not download it. Output: hfdraco_encoder.js + .wasm; web.sh appends
# encoder_module.js to make build/web/hfdraco_encoder.mjs. It also decodes (the encoder
# measures what it wrote), through the same objects as the decoder module.
set(HFDRACO_ENCODER_SOURCES
  ${hf}/metrics.cc
  ${hf}/mesh_distance.cc
  ${hf}/encoder.cc
  ${hf}/colour_encoder.cc
  ${hf}/geometry/mls.cc
  ${hf}/geometry/knn_graph.cc
  ${hf}/geometry/orientation.cc
  ${hf}/geometry/miniball.cc
  ${hf}/geometry/partition.cc
  ${hf}/geometry/rectangle.cc
  ${hf}/geometry/parameterization.cc
  ${hf}/geometry/resampling.cc
  ${hf}/geometry/colour_resampling.cc
  ${hf}/geometry/height_field_builder.cc
  ${hf}/geometry/unique_points.cc
  ${hf}/coding/arithmetic_encoder.cc
  ${hf}/coding/mask_encoder.cc
  ${hf}/coding/tarp_encoder.cc
  ${hf}/coding/rate_allocation.cc
  ${hf}/coding/point_layer_encoder.cc
  ${hf}/coding/layer_colour_encoder.cc
  ${hf}/point_layer.cc
  ${ext}/point_conversion.cc
  ${ext}/encode_progress.cc
  ${ext}/heightfield_encoder.cc
  ${ext}/heightfield_point_cloud_encoder.cc
  ${ext}/heightfield_attributes_encoder.cc
)
# Draco's encoder for point clouds with sequential attribute coders (the other attributes).
set(DRACO_ENCODER_SOURCES
  ${dr}/compression/attributes/attributes_encoder.cc
  ${dr}/compression/attributes/sequential_attribute_encoder.cc
  ${dr}/compression/attributes/sequential_attribute_encoders_controller.cc
  ${dr}/compression/attributes/sequential_integer_attribute_encoder.cc
  ${dr}/compression/attributes/sequential_normal_attribute_encoder.cc
  ${dr}/compression/attributes/sequential_quantization_attribute_encoder.cc
  ${dr}/compression/attributes/prediction_schemes/prediction_scheme_encoder_factory.cc
  ${dr}/compression/bit_coders/adaptive_rans_bit_encoder.cc
  ${dr}/compression/bit_coders/direct_bit_encoder.cc
  ${dr}/compression/bit_coders/rans_bit_encoder.cc
  ${dr}/compression/bit_coders/symbol_bit_encoder.cc
  ${dr}/compression/entropy/shannon_entropy.cc
  ${dr}/compression/entropy/symbol_encoding.cc
  ${dr}/compression/point_cloud/point_cloud_encoder.cc
  ${dr}/core/encoder_buffer.cc
  ${dr}/metadata/metadata_encoder.cc
)
add_executable(hfdraco_encoder_core
  ${CMAKE_CURRENT_SOURCE_DIR}/hfdraco_encoder_wasm.cc ${HFDRACO_ENCODER_SOURCES}
  ${DRACO_ENCODER_SOURCES} $<TARGET_OBJECTS:hfdraco_wasm_shared>)
hfdraco_wasm_target(hfdraco_encoder_core)
target_include_directories(hfdraco_encoder_core SYSTEM PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/nanoflann")
set_source_files_properties(${DRACO_ENCODER_SOURCES} PROPERTIES COMPILE_OPTIONS
                            "-Wno-deprecated-declarations")
set_target_properties(hfdraco_encoder_core PROPERTIES OUTPUT_NAME hfdraco_encoder SUFFIX ".js")
target_link_options(hfdraco_encoder_core PRIVATE
  ${common_flags}
  -sMODULARIZE=1 -sEXPORT_NAME=HfdracoEncoderCore -sENVIRONMENT=web,worker
  -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2GB -sABORTING_MALLOC=0
  -sFILESYSTEM=0 -sDYNAMIC_EXECUTION=0 -sTEXTDECODER=2
  "-sEXPORTED_FUNCTIONS=_malloc,_free,_hfe_new,_hfe_free,_hfe_add_attribute,_hfe_set_faces,_hfe_encode,_hfe_error,_hfe_stream,_hfe_stream_size,_hfe_report,_hfe_geometry_report,_hfe_heap_in_use"
  "-sEXPORTED_RUNTIME_METHODS=[]"
  "SHELL:--post-js ${CMAKE_CURRENT_SOURCE_DIR}/encoder_api.js")
set_property(TARGET hfdraco_encoder_core APPEND PROPERTY LINK_DEPENDS
             "${CMAKE_CURRENT_SOURCE_DIR}/encoder_api.js")
