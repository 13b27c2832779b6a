# The Python module posh (pybind11 + numpy, Debian's pybind11-dev python3-dev python3-numpy):
# build/python/posh/ holds the package (posh/*.py and the C++ core _posh), importable with
# PYTHONPATH=build/python; `cmake --install` puts it under POSH_PYTHON_INSTALL_DIR. Built for
# Debian's interpreter /usr/bin/python3 unless Python3_EXECUTABLE says otherwise (a pyenv
# python3 on PATH lacks Debian's numpy, distributed and pytest). Skipped with a message when
# pybind11 or the Python headers are missing.

if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the posh module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "posh Python module: skipped (no Python 3 headers; apt-get install python3-dev)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "posh Python module: skipped (no pybind11; apt-get install pybind11-dev)")
  return()
endif()
message(STATUS "posh Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(POSH_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimisation (it doubles the link time; the work is in libposh).
pybind11_add_module(posh_python MODULE NO_EXTRAS src/posh_module.cpp
  ${PROJECT_SOURCE_DIR}/src/apps/CliUtil.cpp)
set_target_properties(posh_python PROPERTIES CXX_VISIBILITY_PRESET hidden)
# CliUtil: the CLI's checks of time limits and budgets, so that Python rejects what the CLI does.
target_include_directories(posh_python PRIVATE ${PROJECT_SOURCE_DIR}/src/apps)
target_compile_options(posh_python PRIVATE ${POSH_WARNINGS})
target_link_libraries(posh_python PRIVATE posh_lib)
set_target_properties(posh_python PROPERTIES OUTPUT_NAME _posh
  LIBRARY_OUTPUT_DIRECTORY ${POSH_PYTHON_DIR}/posh)

file(GLOB POSH_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/posh/*.py)
foreach(py ${POSH_PYTHON_SOURCES})
  get_filename_component(name ${py} NAME)
  configure_file(${py} ${POSH_PYTHON_DIR}/posh/${name} COPYONLY)
endforeach()

# lib/, not CMAKE_INSTALL_LIBDIR: Debian's python3 looks in /usr/local/lib/python3.X/dist-packages,
# while GNUInstallDirs would give lib/x86_64-linux-gnu for the prefix /usr.
set(POSH_PYTHON_INSTALL_DIR
  "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where cmake --install puts the posh package (relative to the prefix)")
install(TARGETS posh_python LIBRARY DESTINATION ${POSH_PYTHON_INSTALL_DIR}/posh)
install(FILES ${POSH_PYTHON_SOURCES} DESTINATION ${POSH_PYTHON_INSTALL_DIR}/posh)

# tests/python: pytest with Debian's interpreter, from the build tree.
if(POSH_BUILD_TESTS)
  add_test(NAME python.pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(POSH_PYTEST_ENV "PYTHONPATH=${POSH_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;POSH_CLI=$<TARGET_FILE:posh>;POSH_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # A sanitized extension module cannot be loaded into Debian's uninstrumented interpreter (the
  # runtime must come first: "cannot allocate memory in static TLS block"), so the test preloads
  # it. The interpreter's own allocations are not ours: no leak report for them.
  if(POSH_SANITIZE)
    if(POSH_SANITIZE MATCHES "thread")
      set(runtime libtsan.so)
    elseif(POSH_SANITIZE MATCHES "address")
      set(runtime libasan.so)
    elseif(POSH_SANITIZE MATCHES "undefined")
      set(runtime libubsan.so)
    endif()
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${runtime}
      OUTPUT_VARIABLE runtime_path OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(runtime_path "${runtime_path}" REALPATH)
    # ASan intercepts __cxa_throw by looking up the real one when it starts; in a C interpreter
    # libstdc++ arrives later, with the module, and every C++ exception then aborts. Preloaded
    # after the runtime, it is there in time.
    if(runtime STREQUAL "libasan.so")
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6
        OUTPUT_VARIABLE stdcxx_path OUTPUT_STRIP_TRAILING_WHITESPACE)
      get_filename_component(stdcxx_path "${stdcxx_path}" REALPATH)
      string(APPEND runtime_path " ${stdcxx_path}")
    endif()
    list(APPEND POSH_PYTEST_ENV "LD_PRELOAD=${runtime_path}"
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 300 LABELS python
    ENVIRONMENT "${POSH_PYTEST_ENV}")
endif()
