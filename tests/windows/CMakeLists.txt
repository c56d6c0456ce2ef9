# Tests of the Windows cross-build (windows-release preset), run by CTest on the build machine:
# the binaries' imports (objdump), and the programs and the cross-built tclsh86.exe under Wine beside the
# Linux build (MILLCELL_LINUX_BUILD, the release preset's build/), tests/windows/wine_cases.tcl.
find_program(MILLCELL_HOST_TCLSH NAMES tclsh8.6 tclsh NO_CMAKE_FIND_ROOT_PATH REQUIRED)
find_program(MILLCELL_MINGW_OBJDUMP NAMES ${MILLCELL_MINGW_HOST}-objdump NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(MILLCELL_LINUX_BUILD ${PROJECT_SOURCE_DIR}/build CACHE PATH "The Linux build whose output the Wine runs must equal")
set(MILLCELL_SAMPLES_DIR ${PROJECT_SOURCE_DIR}/../shared/data/clsf CACHE PATH "The real NX samples")

# Only Windows' own DLLs: no libstdc++-6, libgcc_s, libwinpthread-1, no tcl86.dll (stubs), and the
# extension exports Millcell_Init.
set(shipped $<TARGET_FILE:millcell-info> $<TARGET_FILE:millcell-calibrate> $<TARGET_FILE:millcell-make-toolpath>)
if(MILLCELL_BUILD_TCL)
  list(APPEND shipped $<TARGET_FILE:millcell_tcl>)
endif()
add_test(NAME windows/imports
         COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${MILLCELL_MINGW_OBJDUMP} "-DFILES=${shipped}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/imports.cmake)

if(NOT MILLCELL_WINE OR NOT MILLCELL_BUILD_TCL)
  message(STATUS "Wine not found (or no Tcl extension): the Windows build's Wine tests are not added")
  return()
endif()
set(tclsh86 ${MILLCELL_WINDOWS_TCL}/bin/tclsh86.exe)
set(wine_env WINEPREFIX=${PROJECT_BINARY_DIR}/wineprefix WINEDEBUG=-all WINEDLLOVERRIDES=mscoree,mshtml=
             LC_ALL=C.UTF-8 MILLCELL_WINE=${MILLCELL_WINE} MILLCELL_WIN_TCLSH=${tclsh86}
             MILLCELL_WIN_BUILD=${PROJECT_BINARY_DIR} MILLCELL_LINUX_BUILD=${MILLCELL_LINUX_BUILD}
             MILLCELL_SOURCE_DIR=${PROJECT_SOURCE_DIR} MILLCELL_SAMPLES_DIR=${MILLCELL_SAMPLES_DIR})

# Creates the Wine prefix once and starts one wineserver for all cases (it ends 30 s after the last
# Wine process; its output must not hold CTest's pipe open).
get_filename_component(wine_dir ${MILLCELL_WINE} DIRECTORY)
find_program(MILLCELL_WINESERVER NAMES wineserver64 wineserver PATHS ${wine_dir} NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(quiet "</dev/null >/dev/null 2>&1")
add_test(NAME windows/wine-prefix
         COMMAND sh -c "\"$1\" -p30 ${quiet}; [ -f \"$WINEPREFIX/system.reg\" ] || \"$2\" wineboot --init ${quiet}; \"$2\" \"$3\" ${quiet}"
                 -- ${MILLCELL_WINESERVER} ${MILLCELL_WINE} ${PROJECT_BINARY_DIR}/bin/millcell-info.exe)
set_tests_properties(windows/wine-prefix PROPERTIES FIXTURES_SETUP wine ENVIRONMENT "${wine_env}")

foreach(case IN ITEMS package eps_block nx_samples replace bad_output calibration launchers)
  add_test(NAME windows/${case} COMMAND ${MILLCELL_HOST_TCLSH} ${CMAKE_CURRENT_SOURCE_DIR}/wine_cases.tcl ${case}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(windows/${case} PROPERTIES FIXTURES_REQUIRED wine ENVIRONMENT "${wine_env}"
                       SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

# The win64 zip (cmake/packaging.cmake), unpacked elsewhere, posts the example under Wine.
add_test(NAME windows/archive
         COMMAND ${CMAKE_COMMAND} -DCPACK=${CMAKE_CPACK_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DREFERENCE_POST=${MILLCELL_LINUX_BUILD}/bin/millcell-post -DTCLSH=${tclsh86} -DWINE=${MILLCELL_WINE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/../package/archive_test.cmake)
set_tests_properties(windows/archive PROPERTIES FIXTURES_REQUIRED wine ENVIRONMENT "${wine_env}" TIMEOUT 900)
