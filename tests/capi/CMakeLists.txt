# The C API from plain C (test_capi.c), and cmake --install + find_package(hfdraco) with target
# hfdraco::hfdraco_c from a C project outside the tree, plus the installed Python package.
enable_language(C)
add_executable(test_capi test_capi.c)
target_link_libraries(test_capi PRIVATE hfdraco_c m)
set_target_properties(test_capi PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                           C_EXTENSIONS OFF)
hfdraco_target_defaults(test_capi)
if(HFDRACO_SANITIZE)
  # The instrumented C++ inside libhfdraco_c.so needs UBSan's C++ runtime, which clang links
  # into C++ executables only. The test stays C; only its link line is C++'s.
  set_target_properties(test_capi PROPERTIES LINKER_LANGUAGE CXX)
endif()
add_test(NAME CApi COMMAND test_capi)
set_tests_properties(CApi PROPERTIES TIMEOUT 300)

if(NOT HFDRACO_SANITIZE)
  add_test(NAME CApiInstallAndFindPackage
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install_capi.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer ${HFDRACO_PYTHON})
  set_tests_properties(CApiInstallAndFindPackage PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
