# Tests of the browser side, which scripts/web.sh builds into <build>/web (included from
# tests/CMakeLists.txt). They exit 77 (skipped, with a message) where that build, node or
# Chromium is missing, and read the real models where ../shared/models exists.
set(HFDRACO_WEB_DIR "${CMAKE_BINARY_DIR}/web")
set(HFDRACO_WEB_TMP "${CMAKE_BINARY_DIR}/web_tests")
find_program(HFDRACO_NODE_EXECUTABLE node)
if(HFDRACO_NODE_EXECUTABLE)
  set(web_node ${HFDRACO_NODE_EXECUTABLE})
else()
  set(web_node sh -c "echo 'SKIP: node not found'; exit 77" --)
endif()

# The WebAssembly decoder in Node against hfdraco_decoder: bit-identical positions, the same
# errors, no leaks.
add_test(NAME web_decoder_node
  COMMAND ${web_node} ${PROJECT_SOURCE_DIR}/web/tests/node_decoder_test.mjs
    --web ${HFDRACO_WEB_DIR} --bin ${CMAKE_BINARY_DIR}/bin --tmp ${HFDRACO_WEB_TMP}/node
    --models ${PROJECT_SOURCE_DIR}/../shared/models)
set_tests_properties(web_decoder_node PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# The viewer in headless Chromium: glb files of hfdraco_gltf load with the right point count,
# errors are reported, screenshots show the model.
add_test(NAME web_viewer_chromium
  COMMAND ${web_node} ${PROJECT_SOURCE_DIR}/web/tests/chromium_viewer_test.mjs
    --web ${HFDRACO_WEB_DIR} --bin ${CMAKE_BINARY_DIR}/bin --tmp ${HFDRACO_WEB_TMP}/chromium
    --models ${PROJECT_SOURCE_DIR}/../shared/models)
set_tests_properties(web_viewer_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# The WebAssembly encoder in Node against hfdraco_encoder -threads 1: the same bytes for the
# same input and options, the report, clear errors, no leaks.
add_test(NAME web_encoder_node
  COMMAND ${web_node} ${PROJECT_SOURCE_DIR}/web/tests/node_encoder_test.mjs
    --web ${HFDRACO_WEB_DIR} --bin ${CMAKE_BINARY_DIR}/bin --tmp ${HFDRACO_WEB_TMP}/encoder
    --models ${PROJECT_SOURCE_DIR}/../shared/models)
set_tests_properties(web_encoder_node PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# The glTF-Transform extensions (HFDRACO_point_cloud_compression, Draco with POINTS) and the
# `hfdraco` CLI command against hfdraco_gltf and hfdraco_decoder, with glTF-Validator.
add_test(NAME web_gltf_transform_node
  COMMAND ${web_node} ${PROJECT_SOURCE_DIR}/web/tests/node_gltf_transform_test.mjs
    --web ${HFDRACO_WEB_DIR} --bin ${CMAKE_BINARY_DIR}/bin --tmp ${HFDRACO_WEB_TMP}/gltf_transform
    --models ${PROJECT_SOURCE_DIR}/../shared/models --validator ${CMAKE_BINARY_DIR}/node/node_modules/gltf-validator)
set_tests_properties(web_gltf_transform_node PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
