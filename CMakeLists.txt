# sphflood: SPH shallow-water flood and pollutant-transport forecasting on GeoTIFF terrain.
cmake_minimum_required(VERSION 3.25)
project(sphflood VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(SPHFLOOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHFLOOD_BUILD_TESTS "Build the test suite" ON)
# sphflood is built where it runs (scripts/build.sh), so by default it uses the instructions of
# this machine's CPU (AVX2 on the reference machine: measured +17 % on the bundled reservoir
# scene, docs/performance.md). Turn it off for a binary that must run on other machines.
option(SPHFLOOD_NATIVE "Optimise for the CPU of the build machine (-march=native)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 at -O3 reports a false -Wrestrict inside libstdc++'s std::string concatenation
# (GCC bug 105329, fixed in GCC 13); silence only that one, only there.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
# No fused multiply-add contraction, whatever the target: a pair's term must round the same in
# particle i's row as in j's, or the pairwise exchanges stop cancelling and water, momentum and
# pollutant are no longer conserved to the last bits.
add_compile_options(-ffp-contract=off)
if(SPHFLOOD_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SPHFLOOD_HAS_MARCH_NATIVE)
  if(SPHFLOOD_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
    # GCC 12's AVX-512 intrinsics initialise a placeholder from itself (_mm256_undefined_pd),
    # which -Wmaybe-uninitialized reports wherever Eigen inlines them (GCC bug 105593, fixed
    # in GCC 13); silence only that, only there.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      add_compile_options(-Wno-maybe-uninitialized)
    endif()
  endif()
endif()
if(SPHFLOOD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GDAL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# netCDF-C (Debian libnetcdf-dev) appends the records of forecast.nc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
# libzip (Debian libzip-dev) packs forecast.qgz, the QGIS project of a run.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)

configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/sphflood/core/version.hpp @ONLY)

# sphflood_core: everything that builds without GDAL or HDF5 (physics, terrain lattice, scene).
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/kernels/*.cpp src/terrain/*.cpp src/particles/*.cpp src/neighbors/*.cpp
  src/swe/*.cpp src/transport/*.cpp src/boundaries/*.cpp src/setup/*.cpp src/integrate/*.cpp src/verify/*.cpp src/scene/*.cpp
  src/refine/*.cpp src/verify/cases/*.cpp)
add_library(sphflood_core STATIC ${CORE_SOURCES})
# The bed sampler's kernel weights, the gradient and force passes' kernel terms and the density
# solve's distances are computed in loops GCC vectorises only when std::sqrt need not set errno
# (it never does for the non-negative squared distances there; the results are the same, a
# square root is correctly rounded either way).
set_source_files_properties(src/terrain/bed.cpp src/swe/forces.cpp src/swe/gradients.cpp src/swe/density.cpp
  PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_include_directories(sphflood_core PUBLIC
  ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(sphflood_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE tomlplusplus::tomlplusplus)

# sphflood_io: GDAL rasters in and out, HDF5 snapshots.
# src/verify/scene_cases: verify cases that run a scene through the forecast (they need GDAL).
# src/ensemble: `sphflood ensemble` (members through the forecast, the reduction of their rasters).
file(GLOB IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp src/run/*.cpp src/bench/*.cpp src/verify/scene_cases/*.cpp
  src/ensemble/*.cpp)
add_library(sphflood_io STATIC ${IO_SOURCES})
# Where lab-isolated-obstacle finds its scene and measurements ($SPHFLOOD_LAB_DATA overrides).
set_source_files_properties(src/verify/scene_cases/lab_isolated_obstacle.cpp PROPERTIES
  COMPILE_DEFINITIONS SPHFLOOD_LAB_DATA="${CMAKE_SOURCE_DIR}/tests/data/lab_isolated_obstacle")
target_link_libraries(sphflood_io PUBLIC sphflood_core GDAL::GDAL
  PRIVATE nlohmann_json::nlohmann_json)
# The output grid's kernel weights and the cadence's signal speeds: vectorised only when
# std::sqrt need not set errno (as above).
set_source_files_properties(src/io/field_sampler.cpp src/io/envelope_cadence.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# PUBLIC so that the io tests can read snapshots back through the HDF5 API.
target_include_directories(sphflood_io PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(sphflood_io PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_C_LIBRARIES} PkgConfig::NETCDF PkgConfig::LIBZIP)
# MPI (Debian libopenmpi-dev): `mpirun sphflood ensemble` farms members out over ranks. On by
# default when an MPI is found; without it the ensemble runs its members one after another.
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  option(SPHFLOOD_WITH_MPI "Farm ensemble members out over MPI ranks" ON)
else()
  option(SPHFLOOD_WITH_MPI "Farm ensemble members out over MPI ranks" OFF)
endif()
if(SPHFLOOD_WITH_MPI)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "SPHFLOOD_WITH_MPI=ON but no MPI was found: install libopenmpi-dev (scripts/install_deps.sh)")
  endif()
  target_link_libraries(sphflood_io PRIVATE MPI::MPI_C)
  set_source_files_properties(src/ensemble/member_farm.cpp PROPERTIES COMPILE_DEFINITIONS SPHFLOOD_WITH_MPI)
  find_program(SPHFLOOD_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
endif()
message(STATUS "sphflood: MPI ensembles ${SPHFLOOD_WITH_MPI}")

# The command-line tool.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(sphflood ${CLI_SOURCES})
target_link_libraries(sphflood PRIVATE sphflood_io CLI11::CLI11 nlohmann_json::nlohmann_json)
# `sphflood verify` finds scripts/plot_verification.py in the source tree by default.
target_compile_definitions(sphflood PRIVATE SPHFLOOD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(SPHFLOOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
