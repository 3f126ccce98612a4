cmake_minimum_required(VERSION 3.25)
project(hfdraco VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Height-field point-cloud codec (Ochotta & Saupe 2004) as a Draco encoding method")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HFDRACO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(HFDRACO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HFDRACO_BUILD_TOOLS "Build the command-line tools" ON)
# libFuzzer targets in fuzz/ (clang only: CC=clang-14 CXX=clang++-14). Implies the sanitizers;
# every target of ours also gets libFuzzer's coverage instrumentation (libdraco.so does not).
option(HFDRACO_FUZZ "Build the libFuzzer targets (clang; implies HFDRACO_SANITIZE)" OFF)
if(HFDRACO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HFDRACO_FUZZ needs clang (configure with CC=clang-14 CXX=clang++-14)")
  endif()
  set(HFDRACO_SANITIZE ON)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Warnings, floating-point behaviour and sanitizers for our own targets only (never exported).
# -ffp-contract=off: encoder and decoder must reconstruct bit-identical positions, so no
# translation unit may fuse multiply-adds differently from another.
set(HFDRACO_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
if(HFDRACO_FUZZ)
  list(APPEND HFDRACO_SANITIZER_FLAGS -fsanitize=fuzzer-no-link)
endif()
if(HFDRACO_SANITIZE)
  add_link_options(-fsanitize=address,undefined)
endif()
function(hfdraco_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -ffp-contract=off)
  if(HFDRACO_SANITIZE)
    target_compile_options(${target} PRIVATE ${HFDRACO_SANITIZER_FLAGS})
  endif()
endfunction()

find_package(Threads REQUIRED)
include(third_party/Dependencies.cmake)

add_subdirectory(src/hfcore)
add_subdirectory(src/draco_ext)
add_subdirectory(src/capi)    # libhfdraco_c.so, the C API
add_subdirectory(python)      # the Python module, into <build>/python
if(HFDRACO_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(HFDRACO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HFDRACO_FUZZ OR HFDRACO_BUILD_TESTS OR HFDRACO_BUILD_TOOLS)
  add_subdirectory(fuzz)
endif()

# Installation and a CMake package, so that other projects can find_package(hfdraco): the
# static libraries, the public header (include/hfdraco/hfdraco.h, which needs only Draco's
# headers) and the tools.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS hfcore hfdraco EXPORT hfdracoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/hfdraco/hfdraco.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hfdraco)
install(EXPORT hfdracoTargets NAMESPACE hfdraco::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hfdraco)
configure_package_config_file(cmake/hfdracoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hfdracoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hfdraco)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hfdracoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hfdracoConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hfdracoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hfdraco)
