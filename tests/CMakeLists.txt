# Unit tests mirror the modules (tests/unit/<module>/); ctest label `unit` for all of them.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every test writes its scratch files under the build tree (TMPDIR, which
# std::filesystem::temp_directory_path() and mktemp honour), so that two checkouts or build
# folders running the same test at once never share a folder.
set(SPHFLOOD_TEST_TMP ${CMAKE_BINARY_DIR}/test_tmp)
file(MAKE_DIRECTORY ${SPHFLOOD_TEST_TMP})
set(SPHFLOOD_TEST_ENV "TMPDIR=${SPHFLOOD_TEST_TMP}")

# The shared fixtures (tests/support/, included as "support/<name>.hpp"): particle lattices,
# scratch folders, scene files, synthetic rasters and their read-back, the CLI runner. Header-only:
# the CLI runner needs each target's SPHFLOOD_EXE, and sphflood_core tests must not link GDAL.
add_library(sphflood_test_support INTERFACE)
target_include_directories(sphflood_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

function(sphflood_unit_test name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_link_libraries(test_${name} PRIVATE ${ARGN} sphflood_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE
    SPHFLOOD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SPHFLOOD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SPHFLOOD_EXE="$<TARGET_FILE:sphflood>")
  gtest_discover_tests(test_${name} PROPERTIES LABELS unit ENVIRONMENT ${SPHFLOOD_TEST_ENV} DISCOVERY_TIMEOUT 60)
endfunction()

sphflood_unit_test(core sphflood_core)
sphflood_unit_test(kernels sphflood_core)
sphflood_unit_test(terrain sphflood_core)
sphflood_unit_test(neighbors sphflood_core)
sphflood_unit_test(boundaries sphflood_core)
sphflood_unit_test(verify sphflood_core)
sphflood_unit_test(swe sphflood_core)
sphflood_unit_test(integrate sphflood_core)
sphflood_unit_test(transport sphflood_core)
sphflood_unit_test(scene sphflood_core)
sphflood_unit_test(setup sphflood_core)
sphflood_unit_test(io sphflood_io)
sphflood_unit_test(run sphflood_io)
sphflood_unit_test(cli sphflood_io)
add_dependencies(test_cli sphflood)
sphflood_unit_test(ensemble sphflood_io)
add_dependencies(test_ensemble sphflood)
sphflood_unit_test(refine sphflood_io)
add_dependencies(test_refine sphflood)

# Validation cases against exact solutions: ctest label `validation`.
file(GLOB validation_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*.cpp)
if(validation_sources)
  add_executable(test_validation ${validation_sources})
  target_link_libraries(test_validation PRIVATE sphflood_core sphflood_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_validation PRIVATE SPHFLOOD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(test_validation PROPERTIES LABELS validation ENVIRONMENT ${SPHFLOOD_TEST_ENV} DISCOVERY_TIMEOUT 60)
endif()

# Benchmarks: executables that print tables, never timed tests.
add_executable(sphflood_bench bench/swe_bench.cpp)
target_link_libraries(sphflood_bench PRIVATE sphflood_core)
# Google Benchmark micro-benchmarks of the neighbour search and the kernels (not in ctest).
find_package(benchmark REQUIRED)
add_executable(sphflood_micro_bench bench/micro_bench.cpp)
target_link_libraries(sphflood_micro_bench PRIVATE sphflood_io benchmark::benchmark)

# The outputs open in QGIS as they are (headless QGIS from python3-qgis): label `gis`.
add_test(NAME QgisOpensOutputs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gis/qgis_opens_outputs.sh $<TARGET_FILE:sphflood> ${CMAKE_SOURCE_DIR})
set_tests_properties(QgisOpensOutputs PROPERTIES LABELS gis ENVIRONMENT ${SPHFLOOD_TEST_ENV} TIMEOUT 120)
# A forecast's COGs, forecast.nc and gauges.gpkg as GDAL's Python bindings read them (label `gis`).
add_test(NAME ForecastFilesOpenInGdal
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gis/forecast_files_open_in_gdal.sh $<TARGET_FILE:sphflood> ${CMAKE_SOURCE_DIR})
set_tests_properties(ForecastFilesOpenInGdal PROPERTIES LABELS gis ENVIRONMENT ${SPHFLOOD_TEST_ENV} TIMEOUT 300)
# The forecast's maps in QGIS: concentration and depth rasters with their styles (label `qgis`).
add_test(NAME QgisOpensForecast
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gis/qgis_opens_forecast.sh $<TARGET_FILE:sphflood> ${CMAKE_SOURCE_DIR})
set_tests_properties(QgisOpensForecast PROPERTIES LABELS qgis ENVIRONMENT ${SPHFLOOD_TEST_ENV} TIMEOUT 300)
# forecast.qgz in QGIS: every layer valid and styled as its .qml, the DEM's CRS, the time slider
# stepping through the output times, the flood moving between frames (label `qgis`).
add_test(NAME QgisOpensProject
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gis/qgis_opens_project.sh $<TARGET_FILE:sphflood> ${CMAKE_SOURCE_DIR})
set_tests_properties(QgisOpensProject PROPERTIES LABELS qgis ENVIRONMENT ${SPHFLOOD_TEST_ENV} TIMEOUT 300)

# Stability suite of stiff and extreme scenes (issue 8): ctest label `stress`. Every step of
# every scene is checked (finite fields, depth > 0, C bounds, mass, no time-step collapse);
# the CLI scenes (NaN/inf DEM, CFL 5 built to fail) run `sphflood run` end to end.
file(GLOB stress_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stress/*.cpp)
if(stress_sources)
  add_executable(test_stress ${stress_sources})
  target_link_libraries(test_stress PRIVATE sphflood_io sphflood_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_stress PRIVATE
    SPHFLOOD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SPHFLOOD_EXE="$<TARGET_FILE:sphflood>")
  add_dependencies(test_stress sphflood)
  gtest_discover_tests(test_stress PROPERTIES LABELS stress ENVIRONMENT ${SPHFLOOD_TEST_ENV} DISCOVERY_TIMEOUT 60)
endif()

# `mpirun -np 2 sphflood ensemble` against the serial ensemble (label `mpi`): only in MPI builds.
if(SPHFLOOD_WITH_MPI AND SPHFLOOD_MPIEXEC)
  add_executable(test_mpi mpi/ensemble_mpi_test.cpp)
  target_link_libraries(test_mpi PRIVATE sphflood_io sphflood_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_mpi PRIVATE SPHFLOOD_EXE="$<TARGET_FILE:sphflood>" SPHFLOOD_MPIEXEC="${SPHFLOOD_MPIEXEC}")
  add_dependencies(test_mpi sphflood)
  gtest_discover_tests(test_mpi PROPERTIES LABELS mpi ENVIRONMENT ${SPHFLOOD_TEST_ENV} DISCOVERY_TIMEOUT 60)
endif()
