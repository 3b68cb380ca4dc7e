# The fuzz targets: a separate small project, so that the main build does not
# need clang. Built by tests/fuzz/run.sh into build-fuzz/:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
cmake_minimum_required(VERSION 3.22)
project(raycast_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Fuzz CACHE STRING "Build type" FORCE)
endif()

get_filename_component(RAYCAST_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)

# -O1 -g keeps the build quick and the stack traces readable. Every UBSan
# finding aborts (no recovery), so libFuzzer keeps it as a crash.
set(FUZZ_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
               -ffp-contract=off)

file(GLOB_RECURSE RAYCAST_SOURCES CONFIGURE_DEPENDS ${RAYCAST_ROOT}/src/*.cpp)
# The modules no target here fuzzes, with libraries of their own (GDAL for
# terrain), are left out.
list(FILTER RAYCAST_SOURCES EXCLUDE REGEX "/src/(terrain|geom2d)/")
add_library(raycast_fuzzlib STATIC ${RAYCAST_SOURCES})
target_include_directories(raycast_fuzzlib PUBLIC ${RAYCAST_ROOT}/include ${RAYCAST_ROOT}/src ${RAYCAST_ROOT}/tests)
# fuzzer-no-link: coverage instrumentation for the library without a main().
target_compile_options(raycast_fuzzlib PRIVATE ${FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(raycast_fuzzlib PUBLIC fmt::fmt TBB::tbb PNG::PNG)
# raycast maze's Tiled reader (src/maze): zlib and tinyxml2.
find_package(ZLIB REQUIRED)
find_library(RAYCAST_TINYXML2 tinyxml2 REQUIRED)
target_link_libraries(raycast_fuzzlib PUBLIC ZLIB::ZLIB ${RAYCAST_TINYXML2})
# raycast volume's readers (src/volume, fuzz_volume): zlib, nlohmann_json
# (transfer functions), and GDCM for DICOM series (its headers for
# dicom.cpp only; GDCM itself is not instrumented).
find_package(nlohmann_json REQUIRED)
find_path(RAYCAST_GDCM_INCLUDE gdcmImageReader.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
foreach(lib gdcmMSFF gdcmIOD gdcmDSED gdcmDICT gdcmCommon)
  find_library(RAYCAST_${lib} ${lib} REQUIRED)
  target_link_libraries(raycast_fuzzlib PUBLIC ${RAYCAST_${lib}})
endforeach()
target_link_libraries(raycast_fuzzlib PUBLIC nlohmann_json::nlohmann_json)
set(RAYCAST_GDCM_INCLUDES "-isystem" "${RAYCAST_GDCM_INCLUDE}")
set_source_files_properties(${RAYCAST_ROOT}/src/volume/dicom.cpp PROPERTIES COMPILE_OPTIONS "${RAYCAST_GDCM_INCLUDES}")

# The OpenEXR writer (src/io/exr.cpp): OpenEXR's headers and library (not instrumented).
find_package(OpenEXR CONFIG REQUIRED)
target_link_libraries(raycast_fuzzlib PUBLIC OpenEXR::OpenEXR)

foreach(target fuzz_scene fuzz_png fuzz_csg fuzz_mesh fuzz_revolve fuzz_maze fuzz_volume)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE ${FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE raycast_fuzzlib)
endforeach()

# The NFF reader (src/io/nff_reader.hpp): parse or a located raycast::Error.
add_executable(fuzz_nff fuzz_nff.cpp)
target_compile_options(fuzz_nff PRIVATE ${FUZZ_FLAGS} -fsanitize=fuzzer)
target_link_options(fuzz_nff PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_nff PRIVATE raycast_fuzzlib)
