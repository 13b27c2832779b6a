cmake_minimum_required(VERSION 3.16)
project(posh VERSION 0.1.0 LANGUAGES CXX)

# POSH: Planning Online by Switching Homotopies. One library target per layer (posh::posh is all
# of them), one CLI tool (posh), tests (GoogleTest via CTest) and benchmarks (Google Benchmark,
# perf/).

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(POSH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POSH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# BUILD_SHARED_LIBS (default OFF) makes libposh a shared library; both kinds install and export.
include(${PROJECT_SOURCE_DIR}/cmake/Sanitizers.cmake)  # -DPOSH_SANITIZE=address,undefined | thread

include(GNUInstallDirs)

# ---- dependencies (all Debian 12 packages) -------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ompl REQUIRED)           # Debian: OMPL_INCLUDE_DIRS / OMPL_LIBRARIES, no target
find_package(fcl REQUIRED)            # target fcl
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS system filesystem serialization program_options)
find_package(Threads REQUIRED)
# OMPL (variables only on Debian) and CHOLMOD (SuiteSparse 5.12, no CMake config) as imported
# targets posh::ompl and posh::cholmod; the same file is installed for poshConfig.cmake.
include(${PROJECT_SOURCE_DIR}/cmake/poshDependencies.cmake)
if(NOT POSH_DEPENDENCIES_FOUND)
  message(FATAL_ERROR "${POSH_DEPENDENCIES_MESSAGE}")
endif()

# yaml-cpp 0.7 on Debian exports the target "yaml-cpp".
if(TARGET yaml-cpp)
  set(POSH_YAML_TARGET yaml-cpp)
else()
  set(POSH_YAML_TARGET ${YAML_CPP_LIBRARIES})
endif()

set(POSH_WARNINGS -Wall -Wextra)

# ---- libraries: one target per layer -------------------------------------------------------
# Each layer is src/<layer>/*.cpp with its public headers in include/posh/<layer>/. In the build
# tree a layer sees only its own headers and those of the layers it links (each gets a private
# include root holding a link to include/posh/<layer>), so an include of a layer above fails to
# compile. Installed, all headers are under one include/ directory. The layers, bottom up:
#   util gp solver distance   math and the solver; no OMPL, no scenes
#   factors graph homotopy    the trajectory graph over a distance::DistanceSource; no OMPL
#   scene                     obstacles, motion, exact distances (FCL); no OMPL
#   ompl_bridge               the OMPL face of a scene and distance sources over OMPL checkers
#   planners online bench viz the OMPL planners, the online loop, the Monte-Carlo harness, SVG
# posh::posh is all of them, for applications.
set(POSH_LAYER_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/layer-include)
set(POSH_LAYER_TARGETS "")
function(posh_layer layer)
  cmake_parse_arguments(L "" "" "PUBLIC;PRIVATE" ${ARGN})
  set(root ${POSH_LAYER_INCLUDE_ROOT}/${layer})
  file(MAKE_DIRECTORY ${root}/posh)
  if(NOT EXISTS ${root}/posh/${layer})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/posh/${layer} ${root}/posh/${layer} SYMBOLIC)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${layer}/*.cpp)
  set(target posh_${layer})
  if(sources)
    add_library(${target} ${sources})
    target_compile_options(${target} PRIVATE ${POSH_WARNINGS})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>
                                         PRIVATE ${PROJECT_SOURCE_DIR}/src/${layer})
    target_link_libraries(${target} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
    set_target_properties(${target} PROPERTIES OUTPUT_NAME posh_${layer}
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
    target_compile_definitions(${target} PUBLIC $<$<CONFIG:Release>:EIGEN_NO_DEBUG>)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${root}>)
    target_link_libraries(${target} INTERFACE ${L_PUBLIC})
  endif()
  target_include_directories(${target} INTERFACE $<INSTALL_INTERFACE:include>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${layer})
  add_library(posh::${layer} ALIAS ${target})
  set(POSH_LAYER_TARGETS ${POSH_LAYER_TARGETS} ${target} PARENT_SCOPE)
endfunction()

posh_layer(util PUBLIC Eigen3::Eigen)
posh_layer(gp PUBLIC Eigen3::Eigen)
posh_layer(solver PUBLIC Eigen3::Eigen PRIVATE posh::cholmod)
posh_layer(distance PUBLIC Eigen3::Eigen)
posh_layer(factors PUBLIC posh_solver posh_gp posh_distance)
posh_layer(homotopy PUBLIC Eigen3::Eigen)
posh_layer(graph PUBLIC posh_factors posh_solver posh_gp posh_distance posh_util posh_homotopy)
posh_layer(scene PUBLIC posh_distance posh_util PRIVATE fcl ${POSH_YAML_TARGET})
posh_layer(ompl_bridge PUBLIC posh_scene posh_distance posh::ompl
  Boost::system Boost::filesystem Boost::serialization Threads::Threads)
posh_layer(planners PUBLIC posh_ompl_bridge posh_graph PRIVATE posh_scene)
posh_layer(online PUBLIC posh_planners posh_ompl_bridge posh_homotopy posh_util)
posh_layer(bench PUBLIC posh_online posh_planners PRIVATE ${POSH_YAML_TARGET})
posh_layer(viz PUBLIC posh_bench posh_online posh_scene)

# posh::posh: every layer, for applications (and the tests, which span layers).
add_library(posh_lib INTERFACE)
target_link_libraries(posh_lib INTERFACE ${POSH_LAYER_TARGETS})
set_target_properties(posh_lib PROPERTIES EXPORT_NAME posh)
add_library(posh::posh ALIAS posh_lib)

# ---- command-line tool ----------------------------------------------------------------------
file(GLOB POSH_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/apps/*.cpp)
add_executable(posh ${POSH_APP_SOURCES})
target_compile_options(posh PRIVATE ${POSH_WARNINGS})
target_link_libraries(posh PRIVATE posh_lib)
# Installed as posh::cli; finds a shared libposh next to it after installation.
set_target_properties(posh PROPERTIES EXPORT_NAME cli
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# ---- fuzzing: fuzz/CMakeLists.txt (clang only; scripts/fuzz.sh) --------------------------------
option(POSH_BUILD_FUZZ "Build the libFuzzer target fuzz_scene_loader (needs clang)" OFF)
if(POSH_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- demos ----------------------------------------------------------------------------------
# Each demo takes an optional scene path; its default is a committed scene in POSH_SCENES_DIR.
file(GLOB POSH_DEMO_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/demos/*.cpp)
set(POSH_DEMO_TARGETS "")
foreach(src ${POSH_DEMO_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(demo_${name} ${src})
  target_compile_options(demo_${name} PRIVATE ${POSH_WARNINGS})
  target_compile_definitions(demo_${name} PRIVATE POSH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  target_link_libraries(demo_${name} PRIVATE posh_lib)
  list(APPEND POSH_DEMO_TARGETS demo_${name})
endforeach()

# ---- tests: one executable per layer folder under tests/ ------------------------------------
# A folder with its own CMakeLists.txt (tests/consumer) is a separate project, not a layer.
# The tests of the lower layers link only what they test, so they build and run without OMPL
# (and an include of a higher layer fails there too); the other folders link posh::posh.
set(POSH_TEST_LINK_solver posh_solver)
set(POSH_TEST_LINK_gp posh_gp)
set(POSH_TEST_LINK_factors posh_factors posh_scene)
set(POSH_TEST_LINK_graph posh_graph)
set(POSH_TEST_LINK_homotopy posh_homotopy)
set(POSH_TEST_LINK_util posh_util)
set(POSH_TEST_LINK_distance posh_scene)
set(POSH_TEST_LINK_scene posh_scene)
if(POSH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # Tests whose outcome depends on a wall-clock planning budget scale it by this factor
  # (tests/TestTime.h): sanitized code runs several times slower, so the same budget buys
  # fewer iterations than the test was written for.
  if(POSH_SANITIZE)
    set(POSH_TEST_TIME_SCALE 5)
  else()
    set(POSH_TEST_TIME_SCALE 1)
  endif()
  file(GLOB POSH_TEST_DIRS LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/tests/*)
  foreach(dir ${POSH_TEST_DIRS})
    if(IS_DIRECTORY ${dir} AND NOT EXISTS ${dir}/CMakeLists.txt)
      get_filename_component(layer ${dir} NAME)
      file(GLOB layer_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
      if(layer_sources)
        add_executable(test_${layer} ${layer_sources})
        target_compile_options(test_${layer} PRIVATE ${POSH_WARNINGS})
        target_include_directories(test_${layer} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
        target_compile_definitions(test_${layer} PRIVATE
          POSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" POSH_CLI="$<TARGET_FILE:posh>"
          POSH_TEST_TIME_SCALE=${POSH_TEST_TIME_SCALE})
        if(DEFINED POSH_TEST_LINK_${layer})
          set(test_libs ${POSH_TEST_LINK_${layer}})
        else()
          set(test_libs posh_lib)
        endif()
        target_link_libraries(test_${layer} PRIVATE ${test_libs} GTest::gtest GTest::gtest_main)
        add_dependencies(test_${layer} posh)
        gtest_discover_tests(test_${layer} DISCOVERY_TIMEOUT 60)
      endif()
    endif()
  endforeach()

  # tests/demos runs the demo programs: it needs them built and knows where they are.
  if(TARGET test_demos)
    target_compile_definitions(test_demos PRIVATE
      POSH_DEMO_DIR="$<TARGET_FILE_DIR:demo_simple_setup>")
    add_dependencies(test_demos ${POSH_DEMO_TARGETS})
  endif()

  # Installs this build into a scratch prefix, then configures, builds and runs the external
  # project tests/consumer against it (find_package(posh) + posh::posh). See
  # tests/consumer/run_consumer_test.cmake.
  add_test(NAME install.consumer
    COMMAND ${CMAKE_COMMAND}
      -DPOSH_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DPOSH_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-test
      -DCONFIG=$<CONFIG>
      -DGENERATOR=${CMAKE_GENERATOR}
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      "-DSANITIZE_FLAGS=${POSH_SANITIZE_FLAGS}"
      -P ${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer_test.cmake)
  set_tests_properties(install.consumer PROPERTIES TIMEOUT 300 LABELS install)
endif()

# ---- Python module posh: python/CMakeLists.txt (pybind11; skipped if not found) -------------
option(POSH_BUILD_PYTHON "Build the Python module posh (pybind11-dev, python3-dev)" ON)
if(POSH_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---- layer checks: each public header compiles alone, includes outside a layer fail ---------
include(${PROJECT_SOURCE_DIR}/cmake/LayerChecks.cmake)

# ---- performance benchmarks: one executable perf_<name> per file under perf/ -----------------
if(POSH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB POSH_PERF_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/perf/*.cpp)
  foreach(src ${POSH_PERF_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(perf_${name} ${src})
    target_compile_options(perf_${name} PRIVATE ${POSH_WARNINGS})
    target_compile_definitions(perf_${name} PRIVATE POSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(perf_${name} PRIVATE posh_lib benchmark::benchmark)
  endforeach()
  # perf_termination also times the app-checker environments of tests/ompl_conventions.
  target_include_directories(perf_termination PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

# ---- install and package export -------------------------------------------------------------
# cmake --install BUILD --prefix P installs:
#   P/include/posh/...                          public headers
#   P/<libdir>/libposh.a (or .so)               the library
#   P/bin/posh                                  the command-line tool
#   P/share/posh/scenes/...                     the example scenes, maps and tracks
#   P/<libdir>/cmake/posh/poshConfig.cmake ...  find_package(posh): posh::posh, posh::cli
include(CMakePackageConfigHelpers)
set(POSH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/posh)
set(POSH_INSTALL_SCENESDIR ${CMAKE_INSTALL_DATADIR}/posh/scenes)
get_target_property(_posh_type posh_solver TYPE)
if(_posh_type STREQUAL "SHARED_LIBRARY")
  set(POSH_SHARED TRUE)
else()
  set(POSH_SHARED FALSE)
endif()

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/posh
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(TARGETS ${POSH_LAYER_TARGETS} posh_lib posh EXPORT poshTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Scenes with the maps (PGM) and track recordings (TXT) they refer to.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/
  DESTINATION ${POSH_INSTALL_SCENESDIR}
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.pgm" PATTERN "*.txt")
install(EXPORT poshTargets NAMESPACE posh:: DESTINATION ${POSH_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/poshConfig.cmake.in
  ${PROJECT_BINARY_DIR}/poshConfig.cmake
  INSTALL_DESTINATION ${POSH_INSTALL_CMAKEDIR}
  PATH_VARS POSH_INSTALL_SCENESDIR)
# 0.x: a new minor version may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/poshConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/poshConfig.cmake
  ${PROJECT_BINARY_DIR}/poshConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/poshDependencies.cmake
  DESTINATION ${POSH_INSTALL_CMAKEDIR})
