cmake_minimum_required(VERSION 3.25)
project(millcell VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "NX CAM postprocessor and calibration toolkit for redundant robotic milling workcells")

option(MILLCELL_BUILD_TESTS "Build the GoogleTest and tcltest suites" ON)
option(MILLCELL_BUILD_BENCHMARKS "Build the Google Benchmark programs (need Orocos KDL)" ON)
option(MILLCELL_BUILD_TCL "Build the Tcl extension, the MOM runtime and millcell-post" ON)
option(MILLCELL_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; scripts/fuzz builds and runs them)" OFF)
option(MILLCELL_WERROR "Treat compiler warnings as errors (on in the presets)" OFF)
option(MILLCELL_PORTABLE_BINARIES
       "Link the extension and the tools so they run on other systems: libstdc++/libgcc static, no glibc symbol after 2.28 (Linux); everything static but Windows' own DLLs (mingw)" ON)

# C++17 is a usage requirement of the exported targets (target_compile_features); no extensions.
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # build/compile_commands.json, for clang-tidy (scripts/lint --tidy)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# toml++ is used header-only (native/CMakeLists.txt: millcell_toml_reader), so only its headers matter.
if(CMAKE_CROSSCOMPILING)
  # The build machine's headers, copied out of /usr/include (which must not reach a cross compiler's
  # search path: its C library headers would shadow the target's).
  find_path(MILLCELL_TOMLPLUSPLUS_INCLUDE toml++/toml.h PATHS /usr/include NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  file(COPY ${MILLCELL_TOMLPLUSPLUS_INCLUDE}/toml++ DESTINATION ${PROJECT_BINARY_DIR}/host-include)
  set(MILLCELL_TOML_INCLUDE_DIR ${PROJECT_BINARY_DIR}/host-include)
else()
  find_package(tomlplusplus 3 REQUIRED)
  get_target_property(MILLCELL_TOML_INCLUDE_DIR tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
endif()
find_package(Threads REQUIRED)  # the signal watcher of the output layer

# Warning flags for our own targets only (consumers of the installed package do not inherit them),
# per compiler so that an MSVC build is not handed GCC's flags.
add_library(millcell_warnings INTERFACE)
if(MSVC)
  target_compile_options(millcell_warnings INTERFACE /W4 /permissive- $<$<BOOL:${MILLCELL_WERROR}>:/WX>)
else()
  target_compile_options(millcell_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion $<$<BOOL:${MILLCELL_WERROR}>:-Werror>)
endif()

# How the shipped binaries (extension, tools) link: cmake/portable.cmake (millcell_portable).
include(cmake/portable.cmake)

add_subdirectory(report)
add_subdirectory(native)
add_subdirectory(calibration)
if(MILLCELL_BUILD_TCL)
  add_subdirectory(tcl)
endif()

if(MILLCELL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MILLCELL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(MILLCELL_BUILD_FUZZERS OR (MILLCELL_BUILD_TESTS AND NOT WIN32))
  add_subdirectory(tests/fuzz/harness)  # libFuzzer harnesses, and their corpus replay as tests
endif()

# Package export: find_package(millcell) gives millcell::millcell.
include(CMakePackageConfigHelpers)
install(EXPORT millcellTargets NAMESPACE millcell:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/millcell)
configure_package_config_file(cmake/millcell-config.cmake.in ${PROJECT_BINARY_DIR}/millcell-config.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/millcell)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/millcell-config-version.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/millcell-config.cmake ${PROJECT_BINARY_DIR}/millcell-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/millcell)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/millcell/examples)
include(cmake/packaging.cmake)
