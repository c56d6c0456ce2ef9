# The C++ core library, in layers: each layer is a folder (native/include/millcell/<layer>/ for its
# headers, native/src/<layer>/ for its sources) and a static library millcell_<layer> that depends only
# on the layers below it:
#   core    the workcell model, kinematics, rotations, conventions, errors
#   motion  Algorithm 2 (rrs_step), conditioning, Algorithm 1 (tracker), the arm IK, the start search, collision
#   io      every file read and written: the workcell file, the CLSF reader, all-or-nothing output, OS code
#   krl     the KUKA controller: KRL text, the program writer, the interpolation check, cycle time
#   job     the whole-job check and the placement finder
#   report  the job report page
#   post    the post driver (KrlPost, the motion path) and its sinks (sink.hpp: KRL writer, summary, trace,
#           report, job collector)
# millcell::millcell is the whole (an interface library linking every layer).
function(millcell_layer layer)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;DEPENDS")
  add_library(millcell_${layer} STATIC ${arg_SOURCES})
  add_library(millcell::${layer} ALIAS millcell_${layer})
  target_include_directories(millcell_${layer} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(millcell_${layer} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer})
  target_compile_features(millcell_${layer} PUBLIC cxx_std_17)
  target_link_libraries(millcell_${layer} PUBLIC ${arg_DEPENDS} PRIVATE $<BUILD_INTERFACE:millcell_warnings>)
  install(TARGETS millcell_${layer} EXPORT millcellTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

millcell_layer(core DEPENDS Eigen3::Eigen SOURCES
  src/core/format.cpp src/core/rotation.cpp src/core/workcell.cpp src/core/kinematics.cpp)
millcell_layer(motion DEPENDS millcell_core SOURCES
  src/motion/rrs_step.cpp src/motion/conditioning.cpp src/motion/tracker_options.cpp src/motion/tracker.cpp
  src/motion/motion_time.cpp src/motion/arm_ik.cpp src/motion/start_search.cpp src/motion/collision.cpp)
millcell_layer(io DEPENDS millcell_motion SOURCES
  src/io/platform.cpp src/io/atomic_file.cpp src/io/output_set.cpp src/io/output_recovery.cpp src/io/program_parts.cpp
  src/io/toml_text.cpp src/io/workcell_io.cpp src/io/tracker_file.cpp src/io/collision_file.cpp src/io/workcell_file.cpp
  src/io/clsf.cpp src/io/clsf_nurbs.cpp src/io/clsf_rules.cpp src/io/clsf_ude.cpp src/io/data_path.cpp src/io/apt_dialect.cpp
  src/io/staged_file.cpp)
millcell_layer(krl DEPENDS millcell_io SOURCES
  src/krl/krl_format.cpp src/krl/krl_text.cpp src/krl/krl_coupling.cpp src/krl/krl_pose.cpp src/krl/krl_program.cpp
  src/krl/krl_motion.cpp src/krl/krl_settings.cpp src/krl/interpolation_check.cpp src/krl/midpoint_certificate.cpp
  src/krl/cycle_time.cpp)
millcell_layer(job DEPENDS millcell_motion SOURCES src/job/job_check.cpp src/job/placement.cpp)
millcell_layer(report DEPENDS millcell_io SOURCES src/report/report.cpp src/report/report_write.cpp src/report/planned_path.cpp
  ${MILLCELL_REPORT_PAGE_SOURCE})
millcell_layer(post DEPENDS millcell_krl millcell_job millcell_report SOURCES
  src/post/krl_post.cpp src/post/post_arc.cpp src/post/arc_path.cpp src/post/post_failure.cpp src/post/post_collisions.cpp
  src/post/krl_writer.cpp src/post/summary_sink.cpp src/post/trace_sink.cpp src/post/report_sink.cpp
  src/post/job_collector.cpp src/post/verdict.cpp src/post/plausibility.cpp
  src/post/post_settings.cpp)

# Internal (not installed): reading millcell's TOML files (src/io/toml_reader.hpp, toml++ used header-only),
# shared by the io layer and the calibration setup.
add_library(millcell_toml_reader INTERFACE)
target_include_directories(millcell_toml_reader INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src/io)
target_include_directories(millcell_toml_reader SYSTEM INTERFACE ${MILLCELL_TOML_INCLUDE_DIR})
target_compile_definitions(millcell_toml_reader INTERFACE TOML_HEADER_ONLY=1 TOML_ENABLE_FORMATTERS=0)
# toml++ is used header-only, so the installed static library needs nothing of it.
target_link_libraries(millcell_io PRIVATE Threads::Threads $<BUILD_INTERFACE:millcell_toml_reader>)
add_dependencies(millcell_report millcell_report_page)  # the page template is generated (report/CMakeLists.txt)

add_library(millcell INTERFACE)
add_library(millcell::millcell ALIAS millcell)
target_link_libraries(millcell INTERFACE millcell_post)
install(TARGETS millcell EXPORT millcellTargets)
install(DIRECTORY include/millcell DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Internal (not installed, not part of millcell::millcell): the generators of the bundled toolpaths and the
# NX-style CLSF writer (example_paths/millcell/example_paths.hpp), for millcell-make-toolpath, the tests,
# the benchmarks and examples/rrs.
add_library(millcell_example_paths STATIC example_paths/example_paths.cpp)
target_include_directories(millcell_example_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/example_paths)
target_link_libraries(millcell_example_paths PUBLIC millcell::millcell PRIVATE millcell_warnings)

add_executable(millcell-info tools/millcell_info.cpp)
target_link_libraries(millcell-info PRIVATE millcell::millcell millcell_warnings millcell_portable)
# It finds the example cell relative to itself (data_path.hpp): ../share/millcell/ in an installation,
# and in the build tree the copy made here (no path of the build machine is compiled in).
configure_file(${PROJECT_SOURCE_DIR}/examples/workcells/idf_upv_kr15_2.toml
               ${PROJECT_BINARY_DIR}/share/millcell/examples/workcells/idf_upv_kr15_2.toml COPYONLY)
install(TARGETS millcell-info RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# millcell-make-toolpath: regenerates examples/toolpaths/eps_block.cls and makes larger CLSF files.
add_executable(millcell-make-toolpath tools/millcell_make_toolpath.cpp)
target_link_libraries(millcell-make-toolpath PRIVATE millcell_example_paths millcell_warnings millcell_portable)
install(TARGETS millcell-make-toolpath RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
