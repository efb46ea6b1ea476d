cmake_minimum_required(VERSION 3.20)
project(jamrheo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(JAMRHEO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(JAMRHEO_BUILD_TESTS "Build the doctest suites" ON)
option(JAMRHEO_MPI "Build `jamrheo ensemble` with MPI (OpenMPI) when it is found" ON)
option(JAMRHEO_FUZZ "Build libFuzzer targets (clang, with JAMRHEO_SANITIZE; scripts/fuzz.sh)" OFF)
option(JAMRHEO_PYTHON "Build the Python module (pybind11) into <build>/python, for /usr/bin/python3" ON)
# Not under the sanitizers: an instrumented module cannot be loaded into an uninstrumented python.
if(JAMRHEO_SANITIZE)
  set(JAMRHEO_PYTHON OFF)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(SUNDIALS REQUIRED)
# CHOLMOD (SuiteSparse), the supernodal factorisation of large Newton systems.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)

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
  src/neighbor/verlet_cache.cpp
  src/physics/packing.cpp
  src/physics/interactions.cpp
  src/physics/hessian.cpp
  src/physics/rattlers.cpp
  src/physics/observables.cpp
  src/physics/modulus.cpp
  src/physics/modes.cpp
  src/minimize/fire.cpp
  src/minimize/newton.cpp
  src/minimize/strain_step.cpp
  src/minimize/prepare.cpp
  src/io/hdf5_file.cpp
  src/io/packing_file.cpp
  src/io/text_packing.cpp
  src/io/lammps_data.cpp
  src/io/extxyz.cpp
  src/io/exchange.cpp
  src/io/drawing_file.cpp
  src/io/h5md.cpp
  src/protocol/options.cpp
  src/protocol/keys.cpp
  src/integrate/dynamics.cpp
  src/integrate/dynamics_jacobian.cpp
  src/integrate/contact_set.cpp
  src/integrate/dynamics_contacts.cpp
  src/integrate/linearised_scene.cpp
  src/integrate/reduced_newton.cpp
  src/integrate/triplet_assembly.cpp
  src/integrate/supernodal_llt.cpp
  src/integrate/sundials_common.cpp
  src/integrate/cvode_integrator.cpp
  src/integrate/arkode_integrator.cpp
  src/integrate/stiff_integrator.cpp
  src/integrate/integrator.cpp
  src/integrate/velocity_verlet.cpp
  src/integrate/linear_response.cpp
  src/protocol/run_status.cpp
  src/protocol/relax.cpp
  src/protocol/loadings/loading.cpp
  src/protocol/loadings/step_strain.cpp
  src/protocol/loadings/linear_shear.cpp
  src/protocol/loadings/oscillation.cpp
  src/protocol/loadings/oscillation_cycles.cpp
  src/protocol/loadings/shear_reversal.cpp
  src/protocol/loadings/creep.cpp
  src/protocol/contact_episodes.cpp
  src/protocol/contact_events.cpp
  src/protocol/quasistatic.cpp
  src/protocol/study.cpp
  src/analysis/statistics.cpp
  src/analysis/oscillation.cpp
  src/analysis/collapse.cpp
  src/analysis/study_analysis.cpp
  src/analysis/exponents.cpp
  src/analysis/master_curves.cpp
  src/io/quasistatic_file.cpp
  src/io/study_files.cpp
  src/io/analysis_file.cpp
  src/io/folder_lock.cpp
  src/io/study_folder.cpp
  src/io/relax_file.cpp
  src/io/run_columns.cpp
  src/io/sweep_file.cpp
  src/runner/runs.cpp
  src/runner/oscillate.cpp
  src/runner/reports.cpp
  src/runner/study_reports.cpp
  src/runner/sample.cpp
  src/runner/cost_model.cpp
  src/runner/draw.cpp
  src/runner/stop_signals.cpp
  src/runner/ensemble.cpp
)
target_include_directories(jamrheo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(jamrheo SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_include_directories(jamrheo SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_compile_definitions(jamrheo PUBLIC JAMRHEO_VERSION="${PROJECT_VERSION}")
# Only Eigen appears in the public headers; SUNDIALS, HDF5, toml++ and fmt are the library's own.
target_link_libraries(jamrheo
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus SUNDIALS::cvode SUNDIALS::arkode ${HDF5_C_LIBRARIES} ${CHOLMOD_LIBRARY}
          jamrheo_warnings
          jamrheo_sanitize)
target_link_libraries(jamrheo INTERFACE jamrheo_sanitize)
# A study over MPI ranks (runner/ensemble.cpp) when OpenMPI is found; local worker processes always.
find_package(Threads REQUIRED)
target_link_libraries(jamrheo PUBLIC Threads::Threads)
if(JAMRHEO_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(jamrheo PRIVATE MPI::MPI_C)
    set_source_files_properties(src/runner/ensemble.cpp PROPERTIES COMPILE_DEFINITIONS
                                "JAMRHEO_HAVE_MPI;OMPI_SKIP_MPICXX;MPICH_SKIP_MPICXX")
  endif()
endif()

# The subcommands, as a library of their own: the executable's main wires them to the command
# line, and the fuzz targets call their readers.
add_library(jamrheo_commands STATIC src/cli/commands.cpp src/cli/plots.cpp)
target_include_directories(jamrheo_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
target_link_libraries(jamrheo_commands PUBLIC jamrheo fmt::fmt PRIVATE tomlplusplus::tomlplusplus jamrheo_warnings
                                                                jamrheo_sanitize)
target_compile_definitions(jamrheo_commands PRIVATE JAMRHEO_PYTHON_DIR="${CMAKE_CURRENT_SOURCE_DIR}/src/analysis")
add_executable(jamrheo_cli src/cli/main.cpp)
set_target_properties(jamrheo_cli PROPERTIES OUTPUT_NAME jamrheo)
target_link_libraries(jamrheo_cli PRIVATE jamrheo_commands CLI11::CLI11 jamrheo_warnings jamrheo_sanitize)
message(STATUS "jamrheo ensemble over MPI: ${MPI_C_FOUND}")

# The Python module: python/module.cpp over the runner layer and the subcommands' library, with
# the package python/jamrheo beside it in <build>/python (PYTHONPATH=<build>/python).
if(JAMRHEO_PYTHON)
  if(EXISTS /usr/bin/python3 AND NOT DEFINED Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development)
  find_package(pybind11 CONFIG)
  if(pybind11_FOUND AND Python_FOUND)
    # The static libraries go into a shared module; -fno-semantic-interposition keeps their
    # calls as the executable's (inlined, not through the PLT).
    set_target_properties(jamrheo jamrheo_commands PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(jamrheo PRIVATE -fno-semantic-interposition)
    target_compile_options(jamrheo_commands PRIVATE -fno-semantic-interposition)
    pybind11_add_module(jamrheo_python MODULE NO_EXTRAS python/module.cpp python/keys.cpp python/objects.cpp
                        python/runs.cpp)
    set_target_properties(jamrheo_python PROPERTIES OUTPUT_NAME _jamrheo
                                                    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/jamrheo)
    target_link_libraries(jamrheo_python PRIVATE jamrheo_commands fmt::fmt jamrheo_warnings)
    add_custom_command(TARGET jamrheo_python POST_BUILD
                       COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/python/jamrheo/__init__.py
                               ${CMAKE_BINARY_DIR}/python/jamrheo/__init__.py)
    message(STATUS "jamrheo Python module: ${CMAKE_BINARY_DIR}/python (${Python_EXECUTABLE})")
  else()
    message(FATAL_ERROR "the Python module needs pybind11 and the Python headers: install pybind11-dev and "
                        "python3-dev (scripts/setup.sh does), or configure with -DJAMRHEO_PYTHON=OFF")
  endif()
endif()

if(JAMRHEO_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  # tests/unit/<layer>/ mirrors src/<layer>/; the shared helpers are in tests/unit/.
  file(GLOB_RECURSE JAMRHEO_UNIT_TESTS CONFIGURE_DEPENDS tests/unit/*.cpp)
  add_executable(jamrheo_unit_tests tests/test_main.cpp ${JAMRHEO_UNIT_TESTS})
  target_link_libraries(jamrheo_unit_tests PRIVATE jamrheo doctest::doctest jamrheo_warnings jamrheo_sanitize)
  target_compile_definitions(jamrheo_unit_tests PRIVATE JAMRHEO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(jamrheo_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/unit)
  add_test(NAME unit COMMAND jamrheo_unit_tests)
  set_tests_properties(unit PROPERTIES LABELS "unit")

  add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli/run_cli_tests.sh $<TARGET_FILE:jamrheo_cli>)
  set_tests_properties(cli PROPERTIES LABELS "cli")
  # Bad values for every key of every subcommand, generated from `jamrheo keys` (about 1200 runs;
  # in the plain build only, label catalogue: under the sanitizers it adds minutes and no checks).
  add_test(NAME bad_input COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli/bad_input_catalogue.py
                                  $<TARGET_FILE:jamrheo_cli>)
  set_tests_properties(bad_input PROPERTIES LABELS "catalogue" TIMEOUT 900)
  # SIGKILL at 20 random moments of each protocol, a file-size limit, corrupted checkpoints.
  # No include reaches up the layers (README, "Design").
  add_test(NAME layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/layers/check_layers.py
                               ${CMAKE_CURRENT_SOURCE_DIR})
  # Small runs of every protocol against tests/regression/reference.json (regenerate with --regen).
  add_test(NAME regression COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/regression/regression.py
                                   $<TARGET_FILE:jamrheo_cli>)
  set_tests_properties(regression PROPERTIES LABELS reference)
  # The README's exponent table is the one the committed studies' exponents.json give.
  add_test(NAME readme_exponents COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/readme_exponents.py --check)
  # docs/keys.md is the one the key tables give (regenerate: scripts/gen_keys_doc.py build/jamrheo).
  add_test(NAME docs_keys COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/gen_keys_doc.py
                                  $<TARGET_FILE:jamrheo_cli> --check)
  # docs/file-formats.md's run-file layout against files the writer makes.
  add_test(NAME docs_formats COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/gen_formats_doc.py
                                     $<TARGET_FILE:jamrheo_cli> --check)
  if(TARGET jamrheo_python)
    # The Python module under pytest (tests/python/).
    add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/python)
    set_tests_properties(python PROPERTIES LABELS "python" ENVIRONMENT
                         "PYTHONPATH=${CMAKE_BINARY_DIR}/python;JAMRHEO_CLI=$<TARGET_FILE:jamrheo_cli>" TIMEOUT 900)
  endif()
  add_test(NAME faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli/faults.sh $<TARGET_FILE:jamrheo_cli> 20)
  set_tests_properties(faults PROPERTIES LABELS "faults" TIMEOUT 1800)

  file(GLOB JAMRHEO_VALIDATION_TESTS CONFIGURE_DEPENDS tests/validation/*.cpp)
  add_executable(jamrheo_validation tests/test_main.cpp ${JAMRHEO_VALIDATION_TESTS})
  target_link_libraries(jamrheo_validation PRIVATE jamrheo fmt::fmt doctest::doctest jamrheo_warnings jamrheo_sanitize)
  # Long physics validations: opt-in with `ctest -L validation`; the default run is `ctest -LE validation`.
  add_test(NAME validation COMMAND jamrheo_validation)
  set_tests_properties(validation PROPERTIES LABELS "validation" TIMEOUT 7200)
  # Forces and stress against LAMMPS (Debian's lmp) through an exported data file; skipped without lmp.
  add_test(NAME lammps COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/validation/lammps_forces.sh $<TARGET_FILE:jamrheo_cli>)
  set_tests_properties(lammps PROPERTIES LABELS "validation;lammps" SKIP_RETURN_CODE 77)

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
