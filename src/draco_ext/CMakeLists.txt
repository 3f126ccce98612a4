# hfdraco: the height-field method inside Draco's container, decode dispatch, glTF.
add_library(hfdraco STATIC
  status_convert.cc
  heightfield_decoder.cc
  decode.cc
  stock_encode.cc
  geometry_io.cc
  las_reader.cc
  point_conversion.cc
  heightfield_encoder.cc
  encode_progress.cc
  heightfield_point_cloud_encoder.cc
  heightfield_point_cloud_decoder.cc
  heightfield_attributes_encoder.cc
  heightfield_attributes_decoder.cc
  public_api.cc
)
target_include_directories(hfdraco PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hfdraco PUBLIC hfcore draco::draco)
hfdraco_target_defaults(hfdraco)

# glTF pipeline (compress / expand point-cloud primitives): its own library, so that only its
# users need the JSON library.
#
# tinygltf: exactly one copy is in every process, the one inside libdraco.so, used only by
# Draco's own glTF reader (ReadGeometryFile on .gltf/.glb). Our code calls no tinygltf and we
# do not link TinyGLTF::TinyGLTF, on purpose:
#  - libdraco.so (1.5.5, DRACO_TRANSCODER_SUPPORTED) exports tinygltf compiled from an older
#    header than the installed tiny_gltf.h 2.7: its tinygltf::WriteImageData takes
#    (const std::string *, const std::string *, Image *, bool, void *), 2.7's takes
#    (..., const Image *, bool, std::string *, void *). No installed header matches that copy,
#    so using it through tiny_gltf.h would be an ODR violation.
#  - libdraco.so calls its own tinygltf through the PLT (R_X86_64_JUMP_SLOT relocations for
#    e.g. TinyGLTF::LoadFromString), so a second definition from Debian's libtinygltf.so, or
#    from TINYGLTF_IMPLEMENTATION compiled into an executable (which exports it), would
#    interpose: whichever comes first serves both our calls and Draco's, one with the wrong ABI.
# The JSON is handled with nlohmann::json directly, which also keeps everything we do not touch
# byte for byte. tests/test_gltf_tool.cc checks with nm/readelf that no binary of ours defines
# a tinygltf symbol or needs libtinygltf.
add_library(hfdraco_gltf_pipeline STATIC
  gltf_document.cc
  gltf_accessor.cc
  gltf_point_cloud.cc
  gltf_compress.cc
  gltf_expand.cc
)
target_link_libraries(hfdraco_gltf_pipeline PUBLIC hfdraco nlohmann_json::nlohmann_json)
hfdraco_target_defaults(hfdraco_gltf_pipeline)

# Tiler (hfdraco_tiles): streamed input, octree split by count, spill files, tile encodes into
# height-field glb files, 3D Tiles 1.1 tileset.json (docs/tiles.md). A library of its own
# because it writes glTF: hfdraco_gltf_pipeline sits on top of hfdraco, so these files cannot
# be in hfdraco itself.
add_library(hfdraco_tiler STATIC
  tiles/tile_reader.cc
  tiles/octree_split.cc
  tiles/tile_store.cc
  tiles/tileset_writer.cc
  tiles/tiler.cc
)
target_link_libraries(hfdraco_tiler PUBLIC hfdraco_gltf_pipeline Threads::Threads)
hfdraco_target_defaults(hfdraco_tiler)
