# A tiny external project that uses an installed POSH the way an app does:
#   cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<posh install prefix>
# Run by the CTest test install.consumer (run_consumer_test.cmake); it is not part of the main
# build.
cmake_minimum_required(VERSION 3.16)
project(posh_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(posh 0.1 REQUIRED)
message(STATUS "posh ${posh_VERSION} config: ${posh_DIR}")

add_executable(posh_consumer main.cpp)
target_compile_options(posh_consumer PRIVATE -Wall -Wextra)
target_link_libraries(posh_consumer PRIVATE posh::posh)

# An app that changes its goal between solves and brings its own moving obstacle.
add_executable(posh_moving_app moving_app.cpp)
target_compile_options(posh_moving_app PRIVATE -Wall -Wextra)
target_link_libraries(posh_moving_app PRIVATE posh::posh)
