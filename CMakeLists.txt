cmake_minimum_required(VERSION 3.22)
project(raycast VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RAYCAST_BUILD_TESTS "Build the tests" ON)
option(RAYCAST_BUILD_BENCH "Build the micro benchmarks" ON)
option(RAYCAST_NATIVE "Optimise for this machine's CPU (-march=native); off keeps any x86-64" OFF)
option(RAYCAST_WERROR "Treat warnings as errors" OFF)

find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 QUIET CONFIG)
# The viewer window (raycast view); the CLI only, never the library.
find_package(SDL2 REQUIRED)
find_package(Threads REQUIRED)

# Warnings and floating-point rules, collected on one interface target.
add_library(raycast_options INTERFACE)
target_compile_options(raycast_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                 -Wold-style-cast -Wcast-align
                                                 # No fused multiply-add: watertight mesh tests rely on
                                                 # edge functions being computed the same way twice.
                                                 -ffp-contract=off)
if(RAYCAST_WERROR)
  target_compile_options(raycast_options INTERFACE -Werror)
endif()
if(RAYCAST_NATIVE)
  target_compile_options(raycast_options INTERFACE -march=native)
endif()

# The library's layers (cmake/layers.txt): one OBJECT library per module
# under src/, linked to the modules it uses as written there, all folded into
# the one installed raycast::raycast. scripts/check_layers.py checks every
# #include against the same graph before anything compiles, so an upward
# include fails the build (and the test layers.includes).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
option(RAYCAST_LAYER_CHECK "Fail the build on an include against cmake/layers.txt" ON)
if(RAYCAST_LAYER_CHECK)
  add_custom_target(raycast_layer_check ALL
    COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --root ${PROJECT_SOURCE_DIR}
    COMMENT "Checking includes against cmake/layers.txt" VERBATIM)
else()
  add_custom_target(raycast_layer_check)
endif()
file(STRINGS ${PROJECT_SOURCE_DIR}/cmake/layers.txt RAYCAST_LAYER_LINES REGEX "^[a-z0-9_]+:")
set(RAYCAST_MODULE_OBJECTS)
foreach(line IN LISTS RAYCAST_LAYER_LINES)
  string(REGEX MATCH "^([a-z0-9_]+):(.*)$" _ "${line}")
  set(module ${CMAKE_MATCH_1})
  string(REGEX REPLACE "#.*$" "" uses "${CMAKE_MATCH_2}")
  separate_arguments(uses)
  file(GLOB_RECURSE module_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${module}/*.cpp)
  add_library(raycast_${module} OBJECT ${module_sources})
  add_dependencies(raycast_${module} raycast_layer_check)
  target_include_directories(raycast_${module} PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(raycast_${module} PRIVATE raycast_options PUBLIC fmt::fmt TBB::tbb PNG::PNG)
  foreach(used IN LISTS uses)
    target_link_libraries(raycast_${module} PUBLIC raycast_${used})
  endforeach()
  list(APPEND RAYCAST_MODULE_OBJECTS $<TARGET_OBJECTS:raycast_${module}>)
endforeach()
add_library(raycast STATIC ${RAYCAST_MODULE_OBJECTS})
add_library(raycast::raycast ALIAS raycast)
target_include_directories(raycast
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(raycast PRIVATE $<BUILD_INTERFACE:raycast_options> PUBLIC fmt::fmt TBB::tbb PNG::PNG)

# What single modules need beyond the common libraries.
# raycast maze (src/maze): Tiled maps are JSON (nlohmann), with zlib/gzip
# layer data (zlib) and .tsx tilesets in XML (tinyxml2).
find_package(ZLIB REQUIRED)
# The library file only: tinyxml2's target adds a Windows-only define to
# every source, which would rebuild (and un-share in ccache) the whole library.
find_library(RAYCAST_TINYXML2 tinyxml2 REQUIRED)
target_link_libraries(raycast_maze PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_link_libraries(raycast PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> ZLIB::ZLIB ${RAYCAST_TINYXML2})

# Terrain (src/terrain, issue 20): GeoTIFF and SRTM .hgt height maps, and PNG
# height codes, are read through GDAL (Debian's libgdal-dev).
# GDAL's headers only where they are used, so the other sources' flags (and
# their compiler cache) stay as they were.
# (-isystem: GDAL's headers are not ours to lint; clang-tidy's header filter matches */include/*.)
find_package(GDAL REQUIRED)
# Not linked: src/terrain/gdal_lazy.cpp opens libgdal by its soname when a
# height map first needs it, so that other commands do not load it and the
# ~110 libraries it needs at start-up (issue 24: `raycast --version` took 180 M
# instructions with them).
file(REAL_PATH "${GDAL_LIBRARY}" RAYCAST_GDAL_REAL)
# (Its soname is the file name up to the major version: libgdal.so.32.3.6.2's
# is libgdal.so.32; file(READ_ELF) reads none here.)
get_filename_component(RAYCAST_GDAL_SONAME "${RAYCAST_GDAL_REAL}" NAME)
string(REGEX REPLACE "^(lib[^.]*\\.so\\.[0-9]+).*$" "\\1" RAYCAST_GDAL_SONAME "${RAYCAST_GDAL_SONAME}")
target_link_libraries(raycast PRIVATE ${CMAKE_DL_LIBS})
set(RAYCAST_GDAL_INCLUDES "")
foreach(dir ${GDAL_INCLUDE_DIRS})
  list(APPEND RAYCAST_GDAL_INCLUDES "-isystem" "${dir}")
endforeach()
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/terrain/loaders.cpp
                            ${PROJECT_SOURCE_DIR}/src/terrain/gdal_lazy.cpp PROPERTIES COMPILE_OPTIONS
                            "${RAYCAST_GDAL_INCLUDES}")
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/terrain/gdal_lazy.cpp PROPERTIES COMPILE_DEFINITIONS
                            "RAYCAST_GDAL_SONAME=\"${RAYCAST_GDAL_SONAME}\"")

# Volume rendering (src/volume): zlib for .nii.gz and gzip NRRD / compressed
# MetaImage voxels; nlohmann_json (header-only) for transfer function files.
target_link_libraries(raycast_volume PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
# DICOM series (src/volume/dicom.cpp) through GDCM (Debian's libgdcm-dev):
# its headers for that file only, as -isystem (not ours to lint), and its
# libraries linked into raycast. Found by name: GDCM's CMake package lists
# the gdcm-tools programs too and warns at every configure where they are
# not installed.
find_path(RAYCAST_GDCM_INCLUDE gdcmImageReader.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
set(RAYCAST_GDCM_LIBRARIES "")
foreach(lib gdcmMSFF gdcmIOD gdcmDSED gdcmDICT gdcmCommon)
  find_library(RAYCAST_${lib} ${lib} REQUIRED)
  list(APPEND RAYCAST_GDCM_LIBRARIES ${RAYCAST_${lib}})
endforeach()
target_link_libraries(raycast PRIVATE ${RAYCAST_GDCM_LIBRARIES})
set(RAYCAST_GDCM_INCLUDES "-isystem" "${RAYCAST_GDCM_INCLUDE}")
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/volume/dicom.cpp PROPERTIES COMPILE_OPTIONS
                            "${RAYCAST_GDCM_INCLUDES}")

# OpenEXR outputs (src/io/exr.cpp, issue 28): float32 depth, normals and
# colour, uint32 ids, multi-part AOV files for compositors (libopenexr-dev).
find_package(OpenEXR CONFIG REQUIRED)
target_link_libraries(raycast_io PRIVATE OpenEXR::OpenEXR)
target_link_libraries(raycast PRIVATE $<BUILD_INTERFACE:OpenEXR::OpenEXR>)

file(GLOB RAYCAST_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/raycast/*.cpp)
add_executable(raycast_cli ${RAYCAST_APP_SOURCES})
set_target_properties(raycast_cli PROPERTIES OUTPUT_NAME raycast)
# src/ for core/edit_distance.hpp (the nearest flag to a misspelt one).
target_include_directories(raycast_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(raycast_cli PRIVATE raycast raycast_options fmt::fmt nlohmann_json::nlohmann_json
                                          Threads::Threads ${CMAKE_DL_LIBS})
# SDL2's headers only: `raycast view` opens the library itself when it needs
# a window (apps/raycast/sdl_library.hpp), so other commands do not load it.
target_include_directories(raycast_cli SYSTEM PRIVATE $<TARGET_PROPERTY:SDL2::SDL2,INTERFACE_INCLUDE_DIRECTORIES>)
if(TARGET CLI11::CLI11)
  target_link_libraries(raycast_cli PRIVATE CLI11::CLI11)
endif()

# Man pages (raycast.1, raycast-COMMAND.1) and bash/zsh completions, written
# by the built CLI from the option tables --help prints (apps/raycast/cli_docs.cpp),
# installed into share/man/man1, share/bash-completion/completions and
# share/zsh/site-functions.
set(RAYCAST_SHARE_DIR ${PROJECT_BINARY_DIR}/share)
add_custom_command(
  OUTPUT ${RAYCAST_SHARE_DIR}/man/man1/raycast.1 ${RAYCAST_SHARE_DIR}/bash-completion/completions/raycast
         ${RAYCAST_SHARE_DIR}/zsh/site-functions/_raycast
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${RAYCAST_SHARE_DIR}/man/man1
  COMMAND raycast_cli --man-pages ${RAYCAST_SHARE_DIR}/man/man1
  COMMAND raycast_cli --completions ${RAYCAST_SHARE_DIR}
  DEPENDS raycast_cli
  COMMENT "Writing the man pages and shell completions" VERBATIM)
add_custom_target(raycast_docs ALL DEPENDS ${RAYCAST_SHARE_DIR}/man/man1/raycast.1)
include(GNUInstallDirs)
install(DIRECTORY ${RAYCAST_SHARE_DIR}/man/man1/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${RAYCAST_SHARE_DIR}/bash-completion/completions/raycast
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(FILES ${RAYCAST_SHARE_DIR}/zsh/site-functions/_raycast DESTINATION ${CMAKE_INSTALL_DATADIR}/zsh/site-functions)

add_executable(embed_example examples/embed/embed.cpp)
target_link_libraries(embed_example PRIVATE raycast::raycast)

if(RAYCAST_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE RAYCAST_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(raycast_tests ${RAYCAST_TEST_SOURCES})
  target_include_directories(raycast_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(raycast_tests PRIVATE raycast raycast_options fmt::fmt TBB::tbb GTest::gtest_main
                                              nlohmann_json::nlohmann_json)
  target_compile_definitions(raycast_tests PRIVATE RAYCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   RAYCAST_BINARY="$<TARGET_FILE:raycast_cli>")
  add_dependencies(raycast_tests raycast_cli)
  # tests/io/exr_test.cpp reads the OpenEXR files back with OpenEXR's own reader.
  target_link_libraries(raycast_tests PRIVATE OpenEXR::OpenEXR)
  # tests/terrain write GeoTIFF and .hgt files with GDAL's C API.
  target_link_libraries(raycast_tests PRIVATE ${GDAL_LIBRARY})
  file(GLOB RAYCAST_TERRAIN_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/terrain/*_test.cpp)
  set_source_files_properties(${RAYCAST_TERRAIN_TESTS} PROPERTIES COMPILE_OPTIONS "${RAYCAST_GDAL_INCLUDES}")
  # tests/volume/dicom_test.cpp writes DICOM series with GDCM's writer.
  target_link_libraries(raycast_tests PRIVATE ${RAYCAST_GDCM_LIBRARIES})
  set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/volume/dicom_test.cpp PROPERTIES COMPILE_OPTIONS
                              "${RAYCAST_GDCM_INCLUDES}")
  include(GoogleTest)
  gtest_discover_tests(raycast_tests DISCOVERY_TIMEOUT 60)
  # The layer check on the tree, and on a copy with one upward include added,
  # which it must refuse.
  add_test(NAME layers.includes COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                                        --root ${PROJECT_SOURCE_DIR})
  add_test(NAME layers.refuses_an_upward_include
           COMMAND ${PROJECT_SOURCE_DIR}/tests/layers/upward_include_test.sh ${PROJECT_SOURCE_DIR})
  # The command line's manners (issue 28): every man page renders without a
  # warning, bash completes commands and flags, a progress bar on a terminal only.
  add_dependencies(raycast_tests raycast_docs)
  add_test(NAME cli.man_pages COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/man_pages_test.sh ${RAYCAST_SHARE_DIR}/man/man1)
  add_test(NAME cli.bash_completion
           COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/completion_test.sh ${RAYCAST_SHARE_DIR} $<TARGET_FILE:raycast_cli>)
  add_test(NAME cli.progress_bar
           COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/progress_test.sh $<TARGET_FILE:raycast_cli> ${PROJECT_SOURCE_DIR})
  add_test(NAME install.find_package
           COMMAND ${PROJECT_SOURCE_DIR}/tests/install/find_package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   "${CMAKE_CXX_FLAGS}")
  # Issue 23: each model of the OpenSCAD corpus weighed by `raycast mass
  # --facets openscad` against openscad's own STL (reference.tsv), 0.1 %.
  # Exit 77 is a skip (a model openscad must mesh, without openscad). The
  # timeout is generous until faceted mass is fast (issue 23's mass part).
  set(RAYCAST_COMPAT_TABLE ${PROJECT_SOURCE_DIR}/tests/data/openscad-compat/reference.tsv)
  set(RAYCAST_COMPAT_ROWS "")
  if(EXISTS ${RAYCAST_COMPAT_TABLE})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RAYCAST_COMPAT_TABLE})
    file(STRINGS ${RAYCAST_COMPAT_TABLE} RAYCAST_COMPAT_ROWS)
    list(POP_FRONT RAYCAST_COMPAT_ROWS)
  endif()
  foreach(row IN LISTS RAYCAST_COMPAT_ROWS)
    string(REGEX REPLACE "\t.*" "" model "${row}")
    add_test(NAME openscad_compat.${model}
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/openscad_compat/check_model.py
                     $<TARGET_FILE:raycast_cli> ${PROJECT_SOURCE_DIR}/tests/data/openscad-compat ${model})
    set_tests_properties(openscad_compat.${model} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
endif()

if(RAYCAST_BUILD_BENCH)
  # Terrain's error table and exact-mode scaling (bench/terrain/run.sh).
  add_executable(raycast_terrain_bench bench/terrain/terrain_bench.cpp)
  target_link_libraries(raycast_terrain_bench PRIVATE raycast raycast_options fmt::fmt TBB::tbb)
  # Implicit solids: time per ray against tape length (bench/implicit/, issue 22).
  add_executable(raycast_implicit_bench bench/implicit/implicit_bench.cpp)
  target_include_directories(raycast_implicit_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(raycast_implicit_bench PRIVATE raycast raycast_options)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(raycast_microbench bench/micro/primitives_bench.cpp)
    target_include_directories(raycast_microbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(raycast_microbench PRIVATE raycast raycast_options benchmark::benchmark)
    if(RAYCAST_BUILD_TESTS)
      # A smoke run only: benchmarks are measured with bench/, not in tests.
      add_test(NAME bench.smoke COMMAND raycast_microbench --benchmark_min_time=0.01)
    endif()
    target_compile_definitions(raycast_microbench PRIVATE RAYCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  # The Embree peer comparison (bench/compare-embree), only where Embree 3 is installed.
  find_package(embree 3 QUIET)
  if(embree_FOUND)
    add_executable(raycast_embree_cast bench/embree/embree_cast.cpp)
    target_include_directories(raycast_embree_cast PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(raycast_embree_cast PRIVATE raycast raycast_options embree fmt::fmt TBB::tbb
                                                      nlohmann_json::nlohmann_json)
    if(RAYCAST_BUILD_TESTS)
      # Embree and raycast must see the same first hits (exit 2 otherwise); timings are for bench/.
      foreach(scene tests/data/spd/balls-2.nff tests/fuzz/corpus/fuzz_nff/05_cones.nff)
        get_filename_component(name ${scene} NAME_WE)
        add_test(NAME bench.embree_agrees.${name}
                 COMMAND raycast_embree_cast ${PROJECT_SOURCE_DIR}/${scene} --size 96x96 --repeat 1 --packets)
      endforeach()
    endif()
  endif()
endif()

# The Python module (issue 25): pybind11 from Debian's pybind11-dev, for the
# interpreter named by Python3_EXECUTABLE (scripts/build.sh: /usr/bin/python3,
# which has Debian's numpy). Built into build/python/raycast (import it with
# PYTHONPATH=build/python), installed into PREFIX/lib/python3/dist-packages,
# tested with pytest through CTest. Skipped when pybind11 is not installed.
option(RAYCAST_PYTHON "Build the Python module" ON)
if(RAYCAST_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
endif()
if(RAYCAST_PYTHON AND pybind11_FOUND AND Python3_Development.Module_FOUND)
  set(RAYCAST_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/raycast)
  pybind11_add_module(raycast_python MODULE NO_EXTRAS python/src/module.cpp)
  set_target_properties(raycast_python PROPERTIES OUTPUT_NAME _raycast LIBRARY_OUTPUT_DIRECTORY ${RAYCAST_PYTHON_DIR})
  target_include_directories(raycast_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(raycast_python PRIVATE raycast raycast_options)
  # The library's symbols bound inside the module and not exported: direct
  # calls instead of PLT stubs on the per-ray path (the executables get that
  # from the linker anyway).
  target_link_options(raycast_python PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)
  file(GLOB RAYCAST_PYTHON_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/raycast/*.py)
  foreach(f IN LISTS RAYCAST_PYTHON_FILES)
    get_filename_component(n ${f} NAME)
    configure_file(${f} ${RAYCAST_PYTHON_DIR}/${n} COPYONLY)
  endforeach()
  # The C++ side of bench/python/bench_python.py (the module's overhead).
  add_executable(raycast_batch_cast bench/python/batch_cast.cpp)
  target_link_libraries(raycast_batch_cast PRIVATE raycast raycast_options fmt::fmt)
  install(TARGETS raycast_python LIBRARY DESTINATION lib/python3/dist-packages/raycast)
  install(FILES ${RAYCAST_PYTHON_FILES} DESTINATION lib/python3/dist-packages/raycast)
  if(RAYCAST_BUILD_TESTS)
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE RAYCAST_NO_PYTEST
                    OUTPUT_QUIET ERROR_QUIET)
    if(RAYCAST_NO_PYTEST EQUAL 0)
      add_executable(raycast_segments_dump python/tests/segments_dump.cpp)
      target_link_libraries(raycast_segments_dump PRIVATE raycast raycast_options fmt::fmt)
      add_dependencies(raycast_python raycast_segments_dump raycast_cli)
      # A sanitizer build's module needs the sanitizer runtime preloaded into
      # the (uninstrumented) interpreter; Python's own allocations are not leaks.
      set(RAYCAST_PYTEST_ENV PYTHONPATH=${PROJECT_BINARY_DIR}/python RAYCAST_BINARY=$<TARGET_FILE:raycast_cli>
                             RAYCAST_SEGMENTS_DUMP=$<TARGET_FILE:raycast_segments_dump>
                             RAYCAST_SOURCE_DIR=${PROJECT_SOURCE_DIR})
      if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib
                        OUTPUT_STRIP_TRAILING_WHITESPACE)
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan_lib
                        OUTPUT_STRIP_TRAILING_WHITESPACE)
        list(APPEND RAYCAST_PYTEST_ENV "LD_PRELOAD=${asan_lib} ${ubsan_lib}" ASAN_OPTIONS=detect_leaks=0)
      endif()
      # -p no:cacheprovider: no .pytest_cache in the source tree. Exit code 5
      # (no tests collected, e.g. every test skipped) is a skip, not a failure.
      add_test(NAME python.pytest
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
      set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${RAYCAST_PYTEST_ENV}" SKIP_RETURN_CODE 5
                                                    TIMEOUT 300)
    else()
      message(STATUS "raycast: pytest or numpy missing for ${Python3_EXECUTABLE}; no Python tests")
    endif()
  endif()
else()
  message(STATUS "raycast: pybind11 or Python's headers not found; no Python module")
endif()

# Installation: headers, the library and an exported raycast::raycast target
# so that find_package(raycast) works.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS raycast EXPORT raycastTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS raycast_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/raycast DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT raycastTargets NAMESPACE raycast:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/raycast)
configure_package_config_file(cmake/raycastConfig.cmake.in ${PROJECT_BINARY_DIR}/raycastConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/raycast)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/raycastConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/raycastConfig.cmake ${PROJECT_BINARY_DIR}/raycastConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/raycast)
