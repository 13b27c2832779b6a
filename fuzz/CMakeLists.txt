# libFuzzer target for the scene loader (clang only), added by -DPOSH_BUILD_FUZZ=ON:
#   fuzz_scene_loader   links posh::scene, which is compiled with coverage instrumentation
#                       (-fsanitize=fuzzer-no-link); combine with -DPOSH_SANITIZE=address,undefined.
# Seed corpus: fuzz/corpus/ (small scenes from scenes/ and tests). See scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "POSH_BUILD_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++); "
                      "found ${CMAKE_CXX_COMPILER_ID}")
endif()

# Coverage feedback from the loader and everything it calls in this project.
target_compile_options(posh_scene PRIVATE -fsanitize=fuzzer-no-link)

add_executable(fuzz_scene_loader ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene_loader.cpp)
target_compile_options(fuzz_scene_loader PRIVATE ${POSH_WARNINGS} -fsanitize=fuzzer-no-link)
target_link_libraries(fuzz_scene_loader PRIVATE posh_scene)
target_link_options(fuzz_scene_loader PRIVATE -fsanitize=fuzzer)
