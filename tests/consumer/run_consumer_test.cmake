# CTest script (cmake -P) of the test install.consumer:
#   1. cmake --install POSH_BINARY_DIR --prefix WORK_DIR/prefix   (a fresh prefix every run)
#   2. checks that the installed package files do not point into the source or build tree
#   3. configures tests/consumer with -DCMAKE_PREFIX_PATH=WORK_DIR/prefix, builds it, runs its
#      two programs (a one-shot plan; an app with a changing goal and its own moving obstacle)
# Inputs (-D): POSH_BINARY_DIR, POSH_SOURCE_DIR, WORK_DIR; optional CONFIG, GENERATOR,
# CXX_COMPILER, SANITIZE_FLAGS (a list: the -fsanitize flags of a POSH_SANITIZE build, which the
# consumer needs too, since a sanitized library only links into a sanitized program).
cmake_minimum_required(VERSION 3.16)

foreach(var POSH_BINARY_DIR POSH_SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer_test.cmake needs -D${var}=...")
  endif()
endforeach()
# CONFIG: the build's configuration (empty for a single-config build without a build type).
set(config_args "")
set(consumer_type Release)
if(CONFIG)
  set(config_args --config ${CONFIG})
  set(consumer_type ${CONFIG})
endif()

set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run_step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(step_output "${out}" PARENT_SCOPE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${name}: ok")
endfunction()

# 1. install
run_step("install" ${CMAKE_COMMAND} --install ${POSH_BINARY_DIR} --prefix ${prefix} ${config_args})

# 2. relocatable package: nothing installed may refer to the source or build tree
file(GLOB_RECURSE config_files ${prefix}/*.cmake)
list(LENGTH config_files n)
if(n LESS 4)
  message(FATAL_ERROR "expected poshConfig, poshConfigVersion, poshTargets, poshDependencies; "
                      "found: ${config_files}")
endif()
foreach(f ${config_files})
  file(READ ${f} text)
  foreach(tree ${POSH_SOURCE_DIR} ${POSH_BINARY_DIR})
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} refers to ${tree}")
    endif()
  endforeach()
endforeach()
foreach(f include/posh/planners/GraphPlanner.h bin/posh)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

# 3. the external project, against the prefix only (no package registries)
set(configure_args -S ${POSH_SOURCE_DIR}/tests/consumer -B ${consumer_build}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${consumer_type}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(GENERATOR)
  list(APPEND configure_args -G ${GENERATOR})
endif()
if(CXX_COMPILER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
if(SANITIZE_FLAGS)
  string(JOIN " " sanitize_flags ${SANITIZE_FLAGS})
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${sanitize_flags}"
       "-DCMAKE_EXE_LINKER_FLAGS=${sanitize_flags}")
endif()
run_step("configure consumer" ${CMAKE_COMMAND} ${configure_args})
string(FIND "${step_output}" "config: ${prefix}/" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the consumer did not use the installed package:\n${step_output}")
endif()
run_step("build consumer" ${CMAKE_COMMAND} --build ${consumer_build} --config ${consumer_type})

set(exe ${consumer_build}/posh_consumer)
if(EXISTS ${consumer_build}/${consumer_type}/posh_consumer)  # multi-config generators
  set(exe ${consumer_build}/${consumer_type}/posh_consumer)
endif()
run_step("run consumer" ${exe})
message(STATUS "consumer output: ${step_output}")
string(FIND "${step_output}" "planner POSH status Exact solution" at)
if(at EQUAL -1)
  message(FATAL_ERROR "unexpected consumer output:\n${step_output}")
endif()

set(moving ${consumer_build}/posh_moving_app)
if(EXISTS ${consumer_build}/${consumer_type}/posh_moving_app)
  set(moving ${consumer_build}/${consumer_type}/posh_moving_app)
endif()
run_step("run the moving app" ${moving})
message(STATUS "moving app output: ${step_output}")
string(FIND "${step_output}" "moving app: all checks passed" at)
if(at EQUAL -1)
  message(FATAL_ERROR "unexpected moving app output:\n${step_output}")
endif()

# 4. the installed tool runs too (and, for a shared libposh, finds it through its RPATH)
run_step("installed posh --help" ${prefix}/bin/posh --help)
