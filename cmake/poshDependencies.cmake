# Imported targets for the two dependencies that have no CMake target on Debian 12:
#   posh::ompl     OMPL 1.5 (its config only sets OMPL_INCLUDE_DIRS / OMPL_LIBRARIES)
#   posh::cholmod  CHOLMOD + SuiteSparse_config (SuiteSparse 5.12 ships no CMake files)
# Used by the top-level CMakeLists.txt and, installed next to it, by poshConfig.cmake, so the
# build tree and an installed tree resolve them the same way. Expects find_package(ompl) to have
# run. Sets POSH_DEPENDENCIES_FOUND (FALSE with POSH_DEPENDENCIES_MESSAGE when something is
# missing); it never stops configuration itself.

set(POSH_DEPENDENCIES_FOUND TRUE)
set(POSH_DEPENDENCIES_MESSAGE "")

if(NOT TARGET posh::ompl)
  if(NOT OMPL_LIBRARIES OR NOT OMPL_INCLUDE_DIRS)
    set(POSH_DEPENDENCIES_FOUND FALSE)
    string(APPEND POSH_DEPENDENCIES_MESSAGE "OMPL (OMPL_INCLUDE_DIRS / OMPL_LIBRARIES) not set. ")
  else()
    add_library(posh::ompl INTERFACE IMPORTED)
    # Imported include directories are SYSTEM: OMPL's headers raise no warnings in our code.
    set_target_properties(posh::ompl PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
  endif()
endif()

if(NOT TARGET posh::cholmod)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(CHOLMOD_LIBRARY cholmod)
  find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
  if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY AND SUITESPARSECONFIG_LIBRARY)
    add_library(posh::cholmod INTERFACE IMPORTED)
    set_target_properties(posh::cholmod PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${CHOLMOD_LIBRARY};${SUITESPARSECONFIG_LIBRARY}")
  else()
    set(POSH_DEPENDENCIES_FOUND FALSE)
    string(APPEND POSH_DEPENDENCIES_MESSAGE
      "CHOLMOD not found (Debian: libsuitesparse-dev; CHOLMOD_INCLUDE_DIR=${CHOLMOD_INCLUDE_DIR}, "
      "CHOLMOD_LIBRARY=${CHOLMOD_LIBRARY}, SUITESPARSECONFIG_LIBRARY=${SUITESPARSECONFIG_LIBRARY}). ")
  endif()
endif()
