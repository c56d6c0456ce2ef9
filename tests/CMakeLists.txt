# GoogleTest suites for the C++ library and tcltest suites for the Tcl extension, all run by CTest.
if(WIN32 AND CMAKE_CROSSCOMPILING)
  # The Windows cross-build's tests: the programs and tclsh86.exe under Wine (tests/windows/).
  add_subdirectory(windows)
  return()
endif()
find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)
find_program(TCLSH NAMES tclsh8.6 tclsh REQUIRED)

# The real NX CLSF samples carry no licence to redistribute, so they live beside the repository. Without
# them their cases skip (and scripts/test says how many); with CI set in the environment they fail.
set(MILLCELL_SAMPLES_DIR "${PROJECT_SOURCE_DIR}/../shared/data/clsf" CACHE PATH "Directory of the real NX CLSF samples")
cmake_path(NORMAL_PATH MILLCELL_SAMPLES_DIR)
if(NOT IS_DIRECTORY "${MILLCELL_SAMPLES_DIR}")
  message(WARNING "Real NX CLSF samples not found in ${MILLCELL_SAMPLES_DIR}: their test cases will skip "
                  "(fail when CI is set). Set MILLCELL_SAMPLES_DIR to their directory.")
endif()

# The core layer (rotations, kinematics against KDL) and the workcell file.
add_executable(millcell_tests
  native/test_rotation.cpp
  native/test_workcell_file.cpp
  native/test_kinematics.cpp
)
target_link_libraries(millcell_tests PRIVATE millcell::millcell GTest::gtest_main ${orocos_kdl_LIBRARIES} millcell_warnings)
target_include_directories(millcell_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(millcell_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(millcell_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The krl and post layers: KRL formatting, program writing, cycle time, the interpolation check, the post driver.
add_executable(millcell_krl_tests native/test_krl_format.cpp native/test_krl_pose.cpp native/test_krl_program.cpp
               native/test_krl_post.cpp native/test_cycle_time.cpp native/test_interpolation_check.cpp
               native/test_midpoint_certificate.cpp
               native/test_verdict.cpp native/test_post_settings.cpp native/test_arc_path.cpp
               native/test_krl_writer.cpp native/test_summary_sink.cpp native/test_trace_sink.cpp
               native/test_report_sink.cpp native/test_job_collector.cpp native/test_post_collisions.cpp)
target_link_libraries(millcell_krl_tests PRIVATE millcell::millcell GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_krl_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(millcell_krl_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Ownership of the models (compile-time checks: a temporary workcell cannot be kept by reference).
add_executable(millcell_ownership_tests native/test_ownership.cpp)
target_link_libraries(millcell_ownership_tests PRIVATE millcell::calibration GTest::gtest_main millcell_warnings)
gtest_discover_tests(millcell_ownership_tests)

# The output layer: atomic files, all-or-nothing output sets, fault injection.
add_executable(millcell_output_tests native/test_output_set.cpp native/test_staged_file.cpp)
target_link_libraries(millcell_output_tests PRIVATE millcell::millcell GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_output_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(millcell_output_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The collision check and the job report's recorder.
add_executable(millcell_report_tests native/test_report.cpp native/test_collision.cpp)
target_link_libraries(millcell_report_tests PRIVATE millcell::millcell GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_report_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(millcell_report_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The io layer's CLSF reader and its APT dialects.
add_executable(millcell_clsf_tests native/test_clsf.cpp native/test_apt_dialect.cpp)
target_link_libraries(millcell_clsf_tests PRIVATE millcell::millcell GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_clsf_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           MILLCELL_SAMPLES_DIR="${MILLCELL_SAMPLES_DIR}")
gtest_discover_tests(millcell_clsf_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The calibration module and millcell-calibrate.
add_executable(millcell_calibration_tests calibration/test_calibration.cpp)
target_link_libraries(millcell_calibration_tests PRIVATE millcell::calibration GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_calibration_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           MILLCELL_CALIBRATE_BIN="$<TARGET_FILE:millcell-calibrate>")
add_dependencies(millcell_calibration_tests millcell-calibrate)
gtest_discover_tests(millcell_calibration_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

if(MILLCELL_BUILD_TCL)
  # The round trip into the post: the calibrated workcell file posts the bundled job; the joint paths of the
  # nominal and the calibrated program compared (millcell-calibrate, then millcell-post twice).
  add_executable(millcell_calibration_round_trip_tests calibration/test_round_trip.cpp)
  target_link_libraries(millcell_calibration_round_trip_tests PRIVATE millcell::calibration GTest::gtest_main millcell_warnings)
  target_compile_definitions(millcell_calibration_round_trip_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             MILLCELL_CALIBRATE_BIN="$<TARGET_FILE:millcell-calibrate>"
                             MILLCELL_POST_BIN="${PROJECT_BINARY_DIR}/bin/millcell-post")
  add_dependencies(millcell_calibration_round_trip_tests millcell-calibrate millcell_tcl)
  gtest_discover_tests(millcell_calibration_round_trip_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# The motion layer: the path tracker, its options, the start search, the example toolpaths.
add_executable(millcell_tracker_tests native/test_tracker.cpp native/test_rrs_step.cpp native/test_conditioning.cpp
               native/test_motion_time.cpp
               native/test_start_search.cpp native/test_arm_ik.cpp)
target_link_libraries(millcell_tracker_tests PRIVATE millcell_example_paths GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_tracker_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(millcell_tracker_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Example programs (examples/rrs/), run as smoke tests: the EPS block with and without the RRS.
add_executable(eps_block_rrs ${PROJECT_SOURCE_DIR}/examples/rrs/eps_block_rrs.cpp)
target_link_libraries(eps_block_rrs PRIVATE millcell::millcell millcell_warnings)
target_compile_definitions(eps_block_rrs PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME examples/eps_block_rrs COMMAND eps_block_rrs)
add_executable(compare_criteria ${PROJECT_SOURCE_DIR}/examples/rrs/compare_criteria.cpp)
target_link_libraries(compare_criteria PRIVATE millcell_example_paths millcell_warnings)
target_compile_definitions(compare_criteria PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME examples/compare_criteria COMMAND compare_criteria)

if(MILLCELL_BUILD_TCL)
  # Every tests/tcl/*.test file is one CTest test, run by tclsh against the build tree's package.
  set(MILLCELL_TCL_TESTS workcell.test)
  list(APPEND MILLCELL_TCL_TESTS tracker.test)  # the path tracker
  list(APPEND MILLCELL_TCL_TESTS mom_def.test mom_events.test mom_errors.test)  # the tclsh MOM runtime
  list(APPEND MILLCELL_TCL_TESTS stock_post.test)  # a stock Siemens Post Builder post (mill3ax) in the runtime
  list(APPEND MILLCELL_TCL_TESTS fast_path.test)  # the runtime's fast path for runs of linear moves
  list(APPEND MILLCELL_TCL_TESTS post_handler.test post_e2e.test post_errors.test post_settings.test post_check.test place.test post_ude.test verdict.test post_apt.test)  # the NX post, millcell-post
  list(APPEND MILLCELL_TCL_TESTS output.test output_faults.test)  # the output guarantees, kills
  list(APPEND MILLCELL_TCL_TESTS report.test)  # the job report and the collision check
  list(APPEND MILLCELL_TCL_TESTS fuzz_corpus.test)  # tests/fuzz/corpus: every finding of the first hardening round
  list(APPEND MILLCELL_TCL_TESTS wine_retry.test)  # the Wine cases' retry rules (tests/windows/wine_retry.tcl), without Wine
  # A sanitizer build (the debug preset) loads instrumented code into an uninstrumented tclsh: the
  # sanitizer runtimes must then come first (LD_PRELOAD); Tcl frees nothing at exit, so no leak check.
  set(MILLCELL_TCLSH_ENV "")
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(MILLCELL_TCLSH_ENV "LD_PRELOAD=${asan}:${ubsan};ASAN_OPTIONS=detect_leaks=0")
  endif()
  foreach(test_file IN LISTS MILLCELL_TCL_TESTS)
    add_test(NAME tcl/${test_file}
             COMMAND ${TCLSH} ${CMAKE_CURRENT_SOURCE_DIR}/tcl/all.tcl ${test_file}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(tcl/${test_file} PROPERTIES
      ENVIRONMENT "TCLLIBPATH=${PROJECT_BINARY_DIR}/lib;MILLCELL_SOURCE_DIR=${PROJECT_SOURCE_DIR};MILLCELL_BINARY_DIR=${PROJECT_BINARY_DIR};MILLCELL_SAMPLES_DIR=${MILLCELL_SAMPLES_DIR};${MILLCELL_TCLSH_ENV}")
  endforeach()
endif()

# The installed package works for its two kinds of users (Tcl and CMake).
add_test(NAME install/package
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR} -DTCLSH=${TCLSH}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install/package PROPERTIES RUN_SERIAL TRUE ENVIRONMENT "${MILLCELL_TCLSH_ENV}")
if(MILLCELL_BUILD_TCL)
  # The linux-x86_64 archive (cmake/packaging.cmake), unpacked elsewhere, posts the example.
  add_test(NAME package/archive
           COMMAND ${CMAKE_COMMAND} -DCPACK=${CMAKE_CPACK_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                   -DREFERENCE_POST=${PROJECT_BINARY_DIR}/bin/millcell-post -DTCLSH=${TCLSH}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/archive_test.cmake)
endif()
if(MILLCELL_PORTABLE_BINARIES AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # The shipped binaries load on glibc 2.28 without the build machine's libstdc++ (cmake/portable.cmake).
  set(shipped $<TARGET_FILE:millcell-info> $<TARGET_FILE:millcell-calibrate> $<TARGET_FILE:millcell-make-toolpath>)
  if(MILLCELL_BUILD_TCL)
    list(APPEND shipped $<TARGET_FILE:millcell_tcl>)
  endif()
  add_test(NAME portability/glibc-2.28
           COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DMAX=2.28 "-DFILES=${shipped}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/portability/glibc_versions.cmake)
endif()
if(MILLCELL_BUILD_TCL)
  # Built against the stub library: the extension must not depend on one libtcl (NX brings its own).
  add_test(NAME tcl/stubs-only
           COMMAND sh -c "readelf -d \"$1\" | grep -q 'NEEDED.*libtcl' && { echo \"$1 links libtcl directly\"; exit 1; }; nm -D --defined-only \"$1\" | grep -q ' Millcell_Init$'"
                   -- $<TARGET_FILE:millcell_tcl>)
endif()

# The calibration report in a headless browser (the job report's chromium and playwright-core): the bundled
# example and a run with seeded outliers (tests/calibration/make_reports.cmake, check_report.js).
find_program(MILLCELL_CHROMIUM NAMES chromium chromium-browser)
set(calibration_report_why "")
if(NOT MILLCELL_REPORT_AVAILABLE)
  set(calibration_report_why "${MILLCELL_REPORT_UNAVAILABLE_REASON}")
elseif(NOT MILLCELL_CHROMIUM)
  set(calibration_report_why "no chromium (apt-get install chromium; scripts/setup does)")
endif()
if(calibration_report_why STREQUAL "")
  set(r ${PROJECT_BINARY_DIR}/Testing/calibration_report)
  add_test(NAME calibration/report-jobs COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/calibration/make_reports.cmake)
  set_tests_properties(calibration/report-jobs PROPERTIES FIXTURES_SETUP calibration_reports)
  add_test(NAME calibration/report-browser COMMAND ${MILLCELL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/calibration/check_report.js
           --case "example,${r}/example,outliers=0" --case "outliers,${r}/outliers,outliers=10")
  set_tests_properties(calibration/report-browser PROPERTIES FIXTURES_REQUIRED calibration_reports RUN_SERIAL TRUE
    ENVIRONMENT "MILLCELL_REPORT_NODE_MODULES=${MILLCELL_REPORT_NODE_MODULES};MILLCELL_CHROMIUM=${MILLCELL_CHROMIUM}")
else()
  add_test(NAME calibration/report-browser COMMAND sh -c "echo 'calibration/report-browser skipped: ${calibration_report_why}'; exit 77")
  set_tests_properties(calibration/report-browser PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The job report in a headless browser (Debian's chromium driven by playwright-core from
# report/package-lock.json): the reports of the EPS block, a 10^6-point raster, a job that collides and one
# that fails at its first point.
if(MILLCELL_BUILD_TCL)
  find_program(MILLCELL_CHROMIUM NAMES chromium chromium-browser)
  set(report_why "")
  if(NOT MILLCELL_REPORT_AVAILABLE)
    set(report_why "${MILLCELL_REPORT_UNAVAILABLE_REASON}")
  elseif(NOT MILLCELL_CHROMIUM)
    set(report_why "no chromium (apt-get install chromium; scripts/setup does)")
  endif()
  if(report_why STREQUAL "")
    add_test(NAME report/jobs COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
             -P ${CMAKE_CURRENT_SOURCE_DIR}/report/make_jobs.cmake)
    set_tests_properties(report/jobs PROPERTIES FIXTURES_SETUP report_jobs)
    set(r ${PROJECT_BINARY_DIR}/Testing/report)
    add_test(NAME report/browser COMMAND ${MILLCELL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/report/check_report.js
             --case "eps,${r}/eps/report.html,${r}/eps/trace.csv,note=built-in KR15/2 defaults,cli=${r}/eps/cli.txt,screenshot=${r}/eps.png"
             --case "raster_1M,${r}/big/report.html,${r}/big/trace.csv"
             --case "flange,${r}/flange/report.html,${r}/flange/trace.csv,failure=flange,rows=32,screenshot=${r}/flange.png"
             --case "under,${r}/under/report.html,-,failure=below the table surface,screenshot=${r}/under.png")
    set_tests_properties(report/browser PROPERTIES FIXTURES_REQUIRED report_jobs RUN_SERIAL TRUE
      ENVIRONMENT "MILLCELL_REPORT_NODE_MODULES=${MILLCELL_REPORT_NODE_MODULES};MILLCELL_CHROMIUM=${MILLCELL_CHROMIUM}")
  else()
    add_test(NAME report/browser COMMAND sh -c "echo 'report/browser skipped: ${report_why}'; exit 77")
    set_tests_properties(report/browser PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()

# The controller's interpolation of a written program, replayed with KDL (tests/e2e/krl_check.tcl runs
# it on every program the e2e tests write).
add_executable(krl_replay e2e/krl_replay.cpp)
target_link_libraries(krl_replay PRIVATE millcell::millcell ${orocos_kdl_LIBRARIES} millcell_warnings)
target_include_directories(krl_replay PRIVATE ${orocos_kdl_INCLUDE_DIRS})

# The job layer: the whole-job check and the placement finder.
add_executable(millcell_job_tests native/test_job_check.cpp native/test_placement.cpp)
target_link_libraries(millcell_job_tests PRIVATE millcell::millcell millcell_example_paths GTest::gtest_main millcell_warnings)
target_compile_definitions(millcell_job_tests PRIVATE MILLCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(millcell_job_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Style: every C++ file is formatted as .clang-format says; clang-tidy
# (.clang-tidy) finds nothing in the translation units outside tests and benchmarks. Both skip when the
# tool is missing and fail then under CI. clang-tidy is not run again in a sanitizer build (the same code).
add_test(NAME lint/clang-format COMMAND ${PROJECT_SOURCE_DIR}/scripts/lint --format)
set_tests_properties(lint/clang-format PROPERTIES SKIP_RETURN_CODE 77)
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  add_test(NAME lint/clang-tidy COMMAND ${PROJECT_SOURCE_DIR}/scripts/lint --tidy --build ${PROJECT_BINARY_DIR})
  set_tests_properties(lint/clang-tidy PROPERTIES SKIP_RETURN_CODE 77)
endif()
# No C++ function or Tcl proc over 80 lines outside tests/ (Universal Ctags; skips without it, fails then under CI).
add_test(NAME lint/function-length COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-function-length)
set_tests_properties(lint/function-length PROPERTIES SKIP_RETURN_CODE 77)
# Layers depend only downward and only io/ opens files (native/CMakeLists.txt).
add_test(NAME lint/layers COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layers)
# The lint tier: scripts/test leaves these to scripts/test-lint (ctest -L lint), .ci/run runs both.
set_tests_properties(lint/clang-format lint/function-length lint/layers PROPERTIES LABELS lint)
if(TEST lint/clang-tidy)
  set_tests_properties(lint/clang-tidy PROPERTIES LABELS lint)
endif()
# Every relative link of README.md, INSTALL.md, CHANGELOG.md and docs/*.md names an existing file (and heading).
add_test(NAME docs/links COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs_links.cmake)
