# Internal (not installed): reading millcell's TOML files (native/internal/toml_reader.hpp, toml++ used
# header-only), shared by the workcell file and the calibration setup.
add_library(millcell_toml_reader INTERFACE)
target_include_directories(millcell_toml_reader INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_include_directories(millcell_toml_reader SYSTEM INTERFACE ${MILLCELL_TOML_INCLUDE_DIR})
target_compile_definitions(millcell_toml_reader INTERFACE TOML_HEADER_ONLY=1 TOML_ENABLE_FORMATTERS=0)

# The C++ core library: workcell model, kinematics, path tracking, KRL writing.
add_library(millcell
  src/atomic_file.cpp
  src/output_set.cpp
  src/platform.cpp
  src/rotation.cpp
  src/workcell.cpp
  src/workcell_io.cpp
  src/workcell_file.cpp
  src/kinematics.cpp
  src/rrs_step.cpp
  src/conditioning.cpp
  src/tracker.cpp
  src/start_search.cpp
  src/job_check.cpp
  src/placement.cpp
  src/interpolation_check.cpp
  src/tracker_options.cpp
  src/toml_text.cpp
  src/clsf.cpp
  src/krl_format.cpp
  src/krl_pose.cpp
  src/krl_program.cpp
  src/krl_post.cpp
  src/cycle_time.cpp
  src/collision.cpp
  src/report.cpp
  ${MILLCELL_REPORT_PAGE_SOURCE}
)
add_library(millcell::millcell ALIAS millcell)
add_dependencies(millcell millcell_report_page)  # the page template is generated (report/CMakeLists.txt)
target_include_directories(millcell PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(millcell PUBLIC cxx_std_17)
target_include_directories(millcell PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# toml++ is used header-only, so the installed static library needs nothing of it.
target_link_libraries(millcell PUBLIC Eigen3::Eigen
                      PRIVATE Threads::Threads $<BUILD_INTERFACE:millcell_warnings> $<BUILD_INTERFACE:millcell_toml_reader>)
set_target_properties(millcell PROPERTIES OUTPUT_NAME millcell)

install(TARGETS millcell EXPORT millcellTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/millcell DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Internal (not installed, not part of millcell::millcell): the generators of the bundled toolpaths and the
# NX-style CLSF writer (example_paths/millcell/example_paths.hpp), for millcell-make-toolpath, the tests,
# the benchmarks and examples/rrs.
add_library(millcell_example_paths STATIC example_paths/example_paths.cpp)
target_include_directories(millcell_example_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/example_paths)
target_link_libraries(millcell_example_paths PUBLIC millcell::millcell PRIVATE millcell_warnings)

add_executable(millcell-info tools/millcell_info.cpp)
target_link_libraries(millcell-info PRIVATE millcell::millcell millcell_warnings millcell_portable)
target_compile_definitions(millcell-info PRIVATE
  MILLCELL_DEFAULT_WORKCELL="${PROJECT_SOURCE_DIR}/examples/workcells/idf_upv_kr15_2.toml")
install(TARGETS millcell-info RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# millcell-make-toolpath: regenerates examples/toolpaths/eps_block.cls and makes larger CLSF files.
add_executable(millcell-make-toolpath tools/millcell_make_toolpath.cpp)
target_link_libraries(millcell-make-toolpath PRIVATE millcell_example_paths millcell_warnings millcell_portable)
install(TARGETS millcell-make-toolpath RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
