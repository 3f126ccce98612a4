# The Python module's tests: pytest under Debian's /usr/bin/python3 (python3-numpy,
# python3-pytest; skipped with a message where they are missing), one ctest per file.
if(HFDRACO_SANITIZE)
  # libhfdraco_c.so is instrumented; loading it into an uninstrumented python needs the ASan
  # runtime preloaded. The C API is tested under the sanitizers by test_capi.
  message(STATUS "Python module tests: not in the sanitizer build")
  return()
endif()
if(NOT EXISTS "${HFDRACO_PYTHON}")
  message(STATUS "Python module tests: ${HFDRACO_PYTHON} not found, not registered")
  return()
endif()
set(environment
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "HFDRACO_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
  "HFDRACO_MODELS_DIR=${PROJECT_SOURCE_DIR}/../shared/models"
  "HFDRACO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
foreach(name encode decode bad_input metrics example tiles_dask)
  add_test(NAME Python.${name}
           COMMAND ${HFDRACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT "${environment}"
                       SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
