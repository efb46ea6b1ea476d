cmake_minimum_required(VERSION 3.20)
project(jamrheo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(JAMRHEO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(JAMRHEO_BUILD_TESTS "Build the doctest suites" ON)
option(JAMRHEO_MPI "Build `jamrheo ensemble` with MPI (OpenMPI) when it is found" ON)
option(JAMRHEO_FUZZ "Build libFuzzer targets (clang, with JAMRHEO_SANITIZE; scripts/fuzz.sh)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(SUNDIALS REQUIRED)

# Warnings are errors on the project's own targets; dependencies come in as system includes.
add_library(jamrheo_warnings INTERFACE)
target_compile_options(jamrheo_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror)

add_library(jamrheo_sanitize INTERFACE)
if(JAMRHEO_SANITIZE)
  target_compile_options(jamrheo_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
    $<$<BOOL:${JAMRHEO_FUZZ}>:-fsanitize=fuzzer-no-link>)
  target_link_options(jamrheo_sanitize INTERFACE -fsanitize=address,undefined)
endif()

add_library(jamrheo
  src/core/version.cpp
  src/geometry/lees_edwards_box.cpp
  src/neighbor/neighbor_list.cpp
  src/physics/packing.cpp
  src/physics/interactions.cpp
  src/physics/hessian.cpp
  src/physics/rattlers.cpp
  src/physics/modulus.cpp
  src/minimize/fire.cpp
  src/minimize/newton.cpp
  src/minimize/prepare.cpp
  src/io/hdf5_file.cpp
  src/io/packing_file.cpp
  src/io/text_packing.cpp
  src/protocol/options.cpp
  src/integrate/dynamics.cpp
  src/integrate/reduced_newton.cpp
  src/integrate/cvode_integrator.cpp
  src/integrate/arkode_integrator.cpp
  src/integrate/stiff_integrator.cpp
  src/integrate/velocity_verlet.cpp
  src/integrate/linear_response.cpp
  src/protocol/relax.cpp
  src/protocol/quasistatic.cpp
  src/protocol/study.cpp
  src/analysis/statistics.cpp
  src/analysis/collapse.cpp
  src/analysis/study_analysis.cpp
  src/io/quasistatic_file.cpp
  src/io/study_files.cpp
  src/io/folder_lock.cpp
  src/io/relax_file.cpp
)
target_include_directories(jamrheo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(jamrheo SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(jamrheo PUBLIC JAMRHEO_VERSION="${PROJECT_VERSION}")
target_link_libraries(jamrheo
  PUBLIC Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus SUNDIALS::cvode SUNDIALS::arkode
  PRIVATE ${HDF5_C_LIBRARIES} jamrheo_warnings jamrheo_sanitize)
target_link_libraries(jamrheo INTERFACE jamrheo_sanitize)

# The subcommands, as a library of their own: the executable's main wires them to the command
# line, and the fuzz targets call their readers.
add_library(jamrheo_commands STATIC src/cli/commands.cpp src/cli/ensemble.cpp src/cli/analyze.cpp)
target_include_directories(jamrheo_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
target_link_libraries(jamrheo_commands PUBLIC jamrheo PRIVATE jamrheo_warnings jamrheo_sanitize)
find_package(Threads REQUIRED)
target_compile_definitions(jamrheo_commands PRIVATE JAMRHEO_PYTHON_DIR="${CMAKE_CURRENT_SOURCE_DIR}/src/analysis")
target_link_libraries(jamrheo_commands PUBLIC Threads::Threads)
if(JAMRHEO_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(jamrheo_commands PUBLIC MPI::MPI_C)
    target_compile_definitions(jamrheo_commands PRIVATE JAMRHEO_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  endif()
endif()
add_executable(jamrheo_cli src/cli/main.cpp)
set_target_properties(jamrheo_cli PROPERTIES OUTPUT_NAME jamrheo)
target_link_libraries(jamrheo_cli PRIVATE jamrheo_commands CLI11::CLI11 jamrheo_warnings jamrheo_sanitize)
message(STATUS "jamrheo ensemble over MPI: ${MPI_C_FOUND}")

if(JAMRHEO_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  file(GLOB JAMRHEO_UNIT_TESTS CONFIGURE_DEPENDS tests/unit/*.cpp)
  add_executable(jamrheo_unit_tests tests/test_main.cpp ${JAMRHEO_UNIT_TESTS})
  target_link_libraries(jamrheo_unit_tests PRIVATE jamrheo doctest::doctest jamrheo_warnings jamrheo_sanitize)
  add_test(NAME unit COMMAND jamrheo_unit_tests)
  set_tests_properties(unit PROPERTIES LABELS "unit")

  add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli/run_cli_tests.sh $<TARGET_FILE:jamrheo_cli>)
  set_tests_properties(cli PROPERTIES LABELS "cli")
  # SIGKILL at 20 random moments of each protocol, a file-size limit, corrupted checkpoints.
  add_test(NAME faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli/faults.sh $<TARGET_FILE:jamrheo_cli> 20)
  set_tests_properties(faults PROPERTIES LABELS "faults" TIMEOUT 1800)

  file(GLOB JAMRHEO_VALIDATION_TESTS CONFIGURE_DEPENDS tests/validation/*.cpp)
  add_executable(jamrheo_validation tests/test_main.cpp ${JAMRHEO_VALIDATION_TESTS})
  target_link_libraries(jamrheo_validation PRIVATE jamrheo doctest::doctest jamrheo_warnings jamrheo_sanitize)
  # Long physics validations: opt-in with `ctest -L validation`; the default run is `ctest -LE validation`.
  add_test(NAME validation COMMAND jamrheo_validation)
  set_tests_properties(validation PROPERTIES LABELS "validation" TIMEOUT 7200)

  # The fuzz targets' regression inputs (every crash fuzzing found) and seed corpora, replayed
  # by an ordinary driver in every build; fuzzing itself is scripts/fuzz.sh (JAMRHEO_FUZZ).
  file(GLOB JAMRHEO_FUZZ_TARGETS CONFIGURE_DEPENDS tests/fuzz/fuzz_*.cpp)
  foreach(src ${JAMRHEO_FUZZ_TARGETS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name}_replay tests/fuzz/replay_main.cpp ${src})
    target_link_libraries(${name}_replay PRIVATE jamrheo_commands jamrheo_warnings jamrheo_sanitize)
    target_compile_definitions(${name}_replay PRIVATE JAMRHEO_FUZZ_SEEDS="${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/seeds")
    add_test(NAME ${name}_regressions
             COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/regressions/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/seeds/${name})
    # HDF5 itself leaks on some of its error paths; those reports are not jamrheo's.
    set_tests_properties(${name}_regressions PROPERTIES LABELS "fuzz-regression" ENVIRONMENT
                         "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/lsan.supp")
  endforeach()
endif()

if(JAMRHEO_FUZZ)
  file(GLOB JAMRHEO_FUZZ_TARGETS CONFIGURE_DEPENDS tests/fuzz/fuzz_*.cpp)
  foreach(src ${JAMRHEO_FUZZ_TARGETS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE jamrheo_commands jamrheo_warnings jamrheo_sanitize)
    target_compile_definitions(${name} PRIVATE JAMRHEO_FUZZ_SEEDS="${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/seeds")
  endforeach()
endif()
