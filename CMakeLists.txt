cmake_minimum_required(VERSION 3.16)
project(posh VERSION 0.1.0 LANGUAGES CXX)

# POSH: Planning Online by Switching Homotopies. One library (posh::posh), one CLI tool (posh),
# tests (GoogleTest via CTest) and benchmarks (Google Benchmark).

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

# ---- dependencies (all Debian 12 packages) -------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ompl REQUIRED)           # Debian: OMPL_INCLUDE_DIRS / OMPL_LIBRARIES, no target
find_package(fcl REQUIRED)            # target fcl
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS system filesystem serialization program_options)
find_package(Threads REQUIRED)
# CHOLMOD (SuiteSparse 5.12) has no CMake config on Debian.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

# yaml-cpp 0.7 on Debian exports the target "yaml-cpp".
if(TARGET yaml-cpp)
  set(POSH_YAML_TARGET yaml-cpp)
else()
  set(POSH_YAML_TARGET ${YAML_CPP_LIBRARIES})
endif()

set(POSH_WARNINGS -Wall -Wextra)

# ---- library --------------------------------------------------------------------------------
file(GLOB_RECURSE POSH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(FILTER POSH_SOURCES EXCLUDE REGEX "/src/apps/")
add_library(posh_lib ${POSH_SOURCES})
add_library(posh::posh ALIAS posh_lib)
set_target_properties(posh_lib PROPERTIES OUTPUT_NAME posh)
target_compile_options(posh_lib PRIVATE ${POSH_WARNINGS})
target_include_directories(posh_lib
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# OMPL's headers, Eigen's and FCL's are in POSH's public headers.
target_include_directories(posh_lib SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS} ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(posh_lib
  PUBLIC Eigen3::Eigen fcl ${OMPL_LIBRARIES} ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY}
         Boost::system Boost::filesystem Boost::serialization Threads::Threads
  PRIVATE ${POSH_YAML_TARGET})
target_compile_definitions(posh_lib PUBLIC $<$<CONFIG:Release>:EIGEN_NO_DEBUG>)

# ---- command-line tool ----------------------------------------------------------------------
file(GLOB POSH_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/apps/*.cpp)
add_executable(posh ${POSH_APP_SOURCES})
target_compile_options(posh PRIVATE ${POSH_WARNINGS})
target_link_libraries(posh PRIVATE posh_lib)

# ---- demos ----------------------------------------------------------------------------------
file(GLOB POSH_DEMO_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/demos/*.cpp)
foreach(src ${POSH_DEMO_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(demo_${name} ${src})
  target_compile_options(demo_${name} PRIVATE ${POSH_WARNINGS})
  target_link_libraries(demo_${name} PRIVATE posh_lib)
endforeach()

# ---- tests: one executable per layer folder under tests/ ------------------------------------
if(POSH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB POSH_TEST_DIRS LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/tests/*)
  foreach(dir ${POSH_TEST_DIRS})
    if(IS_DIRECTORY ${dir})
      get_filename_component(layer ${dir} NAME)
      file(GLOB layer_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
      if(layer_sources)
        add_executable(test_${layer} ${layer_sources})
        target_compile_options(test_${layer} PRIVATE ${POSH_WARNINGS})
        target_include_directories(test_${layer} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
        target_compile_definitions(test_${layer} PRIVATE
          POSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" POSH_CLI="$<TARGET_FILE:posh>")
        target_link_libraries(test_${layer} PRIVATE posh_lib GTest::gtest GTest::gtest_main)
        add_dependencies(test_${layer} posh)
        gtest_discover_tests(test_${layer} DISCOVERY_TIMEOUT 60)
      endif()
    endif()
  endforeach()
endif()

# ---- benchmarks: one executable per file under bench/ ---------------------------------------
if(POSH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB POSH_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${POSH_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(bench_${name} ${src})
    target_compile_options(bench_${name} PRIVATE ${POSH_WARNINGS})
    target_compile_definitions(bench_${name} PRIVATE POSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(bench_${name} PRIVATE posh_lib benchmark::benchmark)
  endforeach()
endif()
