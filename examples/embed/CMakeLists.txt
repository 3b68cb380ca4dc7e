# Builds embed.cpp against an installed raycast:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=/where/raycast/is/installed
cmake_minimum_required(VERSION 3.22)
project(raycast_embed_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(raycast REQUIRED)
add_executable(embed embed.cpp)
target_link_libraries(embed PRIVATE raycast::raycast)
