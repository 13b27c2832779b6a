# The build proves the layering (docs/design.md §2), with the per-layer targets themselves:
#
# 1. Every public header compiles on its own. For each include/posh/<layer>/**.h a generated
#    translation unit includes only that header (twice: #pragma once must hold) and is compiled
#    as an object of posh_headers_<layer>, linked to posh_<layer> alone. A header that relies on
#    an include it does not write, or on a layer its own does not link, fails the build. The
#    header-only layers (gp, distance) are compiled this way too: nothing else compiles them on
#    their own. Single-include TUs at -O0: about 1.5 s of CPU each, some 75 s for the ~50
#    headers on a loaded 2-core machine, once (ccache keeps them). -DPOSH_CHECK_HEADERS=OFF
#    leaves them out.
#
# 2. An include outside a layer's link closure fails to compile (CTest layers.unlinked_includes).
#    For each layer L and each layer H it does not link (every higher layer among them), the
#    object library posh_unlinked_<L> (not built by default) has one TU that includes a header of
#    H, compiled with posh_<L>'s include directories taken transitively, as linking posh_<L>
#    gives them (so the test needs no library built). The test builds those targets, keeping
#    going past errors, and passes only if every one of these TUs fails on exactly that include
#    ("No such file"), so neither a typo nor a target that leaks another layer's headers can
#    make it pass. About 100 TUs, 20-30 s on a loaded machine.
#
# Included from CMakeLists.txt after the layer targets (and enable_testing()).

option(POSH_CHECK_HEADERS "Compile every public header on its own against its layer target" ON)

set(_posh_checks_dir ${PROJECT_BINARY_DIR}/layer-checks)

# Layer names, bottom up, from the targets posh_layer() made.
set(_posh_layers "")
foreach(target ${POSH_LAYER_TARGETS})
  string(REGEX REPLACE "^posh_" "" layer ${target})
  list(APPEND _posh_layers ${layer})
endforeach()

# The layers whose headers a consumer of posh_<layer> sees: the layer and, transitively, the
# layers in its INTERFACE_LINK_LIBRARIES (PUBLIC links; PRIVATE ones appear as $<LINK_ONLY:...>
# there and are skipped, as the compiler never sees their include roots).
function(_posh_layer_closure layer out)
  set(closure ${layer})
  set(pending ${layer})
  while(pending)
    list(POP_FRONT pending current)
    get_target_property(links posh_${current} INTERFACE_LINK_LIBRARIES)
    if(NOT links)
      continue()
    endif()
    foreach(link ${links})
      if(link MATCHES "^posh_(.+)$" AND TARGET ${link})
        set(dep ${CMAKE_MATCH_1})
        if(NOT dep IN_LIST closure)
          list(APPEND closure ${dep})
          list(APPEND pending ${dep})
        endif()
      endif()
    endforeach()
  endwhile()
  set(${out} ${closure} PARENT_SCOPE)
endfunction()

# Each layer's public headers, as paths below include/ ("posh/solver/Types.h").
foreach(layer ${_posh_layers})
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
       ${PROJECT_SOURCE_DIR}/include/posh/${layer}/*.h)
  list(SORT headers)
  set(_posh_headers_${layer} ${headers})
endforeach()

# configure_file rewrites a generated TU only when its text changes, so a re-configure does not
# recompile them.
function(_posh_write_tu path include_line)
  set(POSH_CHECK_INCLUDES "${include_line}")
  configure_file(${PROJECT_SOURCE_DIR}/cmake/LayerCheck.cpp.in ${path} @ONLY)
endfunction()

# ---- 1. every public header on its own --------------------------------------------------------
if(POSH_CHECK_HEADERS)
  foreach(layer ${_posh_layers})
    set(sources "")
    foreach(header ${_posh_headers_${layer}})
      string(REGEX REPLACE "^posh/${layer}/" "" name ${header})
      string(REGEX REPLACE "\\.h$" ".cpp" name ${name})
      set(tu ${_posh_checks_dir}/headers/${layer}/${name})
      _posh_write_tu(${tu} "#include \"${header}\"\n#include \"${header}\"  // #pragma once")
      list(APPEND sources ${tu})
    endforeach()
    if(sources)
      add_library(posh_headers_${layer} OBJECT ${sources})
      target_link_libraries(posh_headers_${layer} PRIVATE posh_${layer})
      target_compile_options(posh_headers_${layer} PRIVATE ${POSH_WARNINGS} -O0 -g0)
    endif()
  endforeach()
endif()

# ---- 2. includes outside a layer's closure fail ------------------------------------------------
if(POSH_BUILD_TESTS)
  set(unlinked_targets "")
  set(unlinked_expected "")
  foreach(layer ${_posh_layers})
    _posh_layer_closure(${layer} closure)
    set(sources "")
    foreach(other ${_posh_layers})
      if(other IN_LIST closure OR NOT _posh_headers_${other})
        continue()
      endif()
      list(GET _posh_headers_${other} 0 header)
      set(tu ${_posh_checks_dir}/unlinked/${layer}/includes_${other}.cpp)
      _posh_write_tu(${tu} "#include \"${header}\"  // must not be found: ${layer} does not link ${other}")
      list(APPEND sources ${tu})
      # "TU|header": the TU must fail on that header.
      list(APPEND unlinked_expected "layer-checks/unlinked/${layer}/includes_${other}.cpp|${header}")
    endforeach()
    if(sources)
      # posh_<layer>'s include directories, transitively (what linking it gives the compiler),
      # without linking it: the test needs no library built, only these TUs preprocessed.
      add_library(posh_unlinked_${layer} OBJECT EXCLUDE_FROM_ALL ${sources})
      target_include_directories(posh_unlinked_${layer}
        PRIVATE $<TARGET_PROPERTY:posh_${layer},INTERFACE_INCLUDE_DIRECTORIES>)
      target_compile_options(posh_unlinked_${layer} PRIVATE -O0 -g0)
      list(APPEND unlinked_targets posh_unlinked_${layer})
    endif()
  endforeach()

  # The native tool's keep-going flag, so that every TU is compiled, not only the first (Ninja
  # also held to two jobs: it would use every core, and its output stays one block per TU).
  if(CMAKE_GENERATOR MATCHES "Ninja")
    set(keep_going "-k;0;-j;2")
  elseif(CMAKE_GENERATOR MATCHES "Makefiles")
    set(keep_going "-k")
  else()
    set(keep_going "")
  endif()
  set(expected_file ${_posh_checks_dir}/unlinked/expected.cmake)
  file(WRITE ${expected_file}.in
    "set(POSH_UNLINKED_TARGETS \"${unlinked_targets}\")\n"
    "set(POSH_UNLINKED_EXPECTED \"${unlinked_expected}\")\n"
    "set(POSH_KEEP_GOING \"${keep_going}\")\n")
  configure_file(${expected_file}.in ${expected_file} COPYONLY)
  add_test(NAME layers.unlinked_includes
    COMMAND ${CMAKE_COMMAND} -DPOSH_BINARY_DIR=${PROJECT_BINARY_DIR} -DCONFIG=$<CONFIG>
      -DEXPECTED=${expected_file} -P ${PROJECT_SOURCE_DIR}/cmake/CheckUnlinkedIncludes.cmake)
  set_tests_properties(layers.unlinked_includes PROPERTIES TIMEOUT 300 LABELS layers)
endif()
