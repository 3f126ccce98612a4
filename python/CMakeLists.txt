# The Python module hfdraco: pure Python over libhfdraco_c.so through ctypes (no compiled
# extension, so it works with any Python 3 and numpy). The build assembles it in
# <build>/python/hfdraco with a copy of the library beside it:
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import hfdraco"
include(GNUInstallDirs)
set(HFDRACO_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)
set(HFDRACO_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
set(sources __init__.py _capi.py tiles.py)
set(outputs)
foreach(f IN LISTS sources)
  add_custom_command(
    OUTPUT ${HFDRACO_PYTHON_BUILD_DIR}/hfdraco/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/hfdraco/${f}
            ${HFDRACO_PYTHON_BUILD_DIR}/hfdraco/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hfdraco/${f})
  list(APPEND outputs ${HFDRACO_PYTHON_BUILD_DIR}/hfdraco/${f})
endforeach()
add_custom_command(
  OUTPUT ${HFDRACO_PYTHON_BUILD_DIR}/hfdraco/libhfdraco_c.so
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:hfdraco_c>
          ${HFDRACO_PYTHON_BUILD_DIR}/hfdraco/libhfdraco_c.so
  DEPENDS hfdraco_c)
list(APPEND outputs ${HFDRACO_PYTHON_BUILD_DIR}/hfdraco/libhfdraco_c.so)
add_custom_target(hfdraco_python ALL DEPENDS ${outputs})

# Installed: the package (without a copy of the library) and _libpath.py naming the installed
# libhfdraco_c.so.0, written at install time so that --prefix is honoured.
foreach(f IN LISTS sources)
  install(FILES hfdraco/${f} DESTINATION ${HFDRACO_PYTHON_INSTALL_DIR}/hfdraco)
endforeach()
install(CODE "
  set(hfdraco_libpath \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/libhfdraco_c.so.0\")
  file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${HFDRACO_PYTHON_INSTALL_DIR}/hfdraco/_libpath.py\"
       \"# Written by cmake --install.\\nLIBRARY = '\${hfdraco_libpath}'\\n\")
")

# Debian's Python (the one with python3-numpy, python3-pytest, python3-open3d), for the tests;
# the first python3 on PATH may be another one.
set(HFDRACO_PYTHON /usr/bin/python3 CACHE FILEPATH "Python that runs the module's tests")
