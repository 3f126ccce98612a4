# libhfdraco_c.so: the plain-C API (include/hfdraco/hfdraco_c.h) for FFI users and the Python
# module. The static libraries are linked in and hidden (version script: hfdraco_* only);
# libdraco.so stays a shared dependency.
include(GNUInstallDirs)
add_library(hfdraco_c SHARED
  hfdraco_c.cc
  # The height-field option table of hfdraco_encoder: same names, ranges and messages.
  ${PROJECT_SOURCE_DIR}/tools/heightfield_flags.cc
)
target_include_directories(hfdraco_c
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(hfdraco_c PRIVATE hfdraco)
target_compile_definitions(hfdraco_c PRIVATE HFDRACO_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(hfdraco_c PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hfdraco_c.map)
target_link_options(hfdraco_c PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/hfdraco_c.map)
if(NOT HFDRACO_SANITIZE)
  # Under the sanitizers the runtime's symbols come from the executable.
  target_link_options(hfdraco_c PRIVATE -Wl,--no-undefined)
endif()
hfdraco_target_defaults(hfdraco_c)

install(TARGETS hfdraco_c EXPORT hfdracoTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/hfdraco/hfdraco_c.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hfdraco)
