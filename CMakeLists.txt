cmake_minimum_required(VERSION 3.25)
project(macdec VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "MacDec-POMDP search-and-rescue simulator and PoEM/iSEM policy learning")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MACDEC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MACDEC_BUILD_TESTS "Build the Catch2 test suite" ON)
option(MACDEC_BUILD_BENCHMARKS "Build the benchmark programs" ON)
# Shared libraries: robot types register themselves when libmacdec_models is loaded.
option(BUILD_SHARED_LIBS "Build the macdec libraries as shared libraries" ON)
option(MACDEC_WITH_MPI "Distribute sweeps over MPI ranks (Open MPI and Boost.MPI)" OFF)
# libFuzzer targets of tests/fuzz (clang only, scripts/fuzz.sh): builds only the libraries and
# the fuzz targets, every library instrumented for libFuzzer, ASan and UBSan.
option(MACDEC_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; no test suite, benchmarks or MPI)" OFF)

include(GNUInstallDirs)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Installed programs find the installed libraries next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# Dependencies: Debian packages only (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)

# Warnings and sanitizers for project code only; third-party headers come in as SYSTEM.
add_library(macdec_warnings INTERFACE)
target_compile_options(macdec_warnings INTERFACE -Wall -Wextra -Werror)
if(MACDEC_SANITIZE)
  target_compile_options(macdec_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(macdec_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(MACDEC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MACDEC_FUZZ=ON needs clang with libFuzzer (CXX=clang++; scripts/fuzz.sh sets it up)")
  endif()
  if(MACDEC_WITH_MPI OR MACDEC_SANITIZE)
    message(FATAL_ERROR "MACDEC_FUZZ=ON builds without MPI and brings its own sanitizers: set MACDEC_WITH_MPI=OFF and MACDEC_SANITIZE=OFF")
  endif()
  # Every library the targets link: coverage for libFuzzer, ASan, and UBSan that aborts on the
  # first report (a report is a crash, never a line in a log).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The program version stamped into every dataset and result file.
add_compile_definitions(MACDEC_VERSION="${PROJECT_VERSION}")

add_subdirectory(engine)
add_subdirectory(models)
add_subdirectory(learning)
add_subdirectory(experiments)

# The Python bindings (python/): on by default when pybind11 and Python's headers are found, with
# Debian's /usr/bin/python3 (the one python3-numpy installs into) unless Python3_EXECUTABLE says
# otherwise, so that another python3 first on the PATH (e.g. pyenv's) is not picked. Off in
# sanitizer and fuzz builds: an uninstrumented interpreter cannot load an ASan-built module.
set(macdec_python_default OFF)
if(NOT MACDEC_FUZZ AND NOT MACDEC_SANITIZE)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the bindings and their tests")
  endif()
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(macdec_python_default ON)
  endif()
endif()
option(MACDEC_PYTHON "Build the Python bindings (pybind11) into build/python" ${macdec_python_default})
if(MACDEC_PYTHON)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 2.10 REQUIRED CONFIG)
  endif()
  add_subdirectory(python)
endif()

include(cmake/install.cmake)

if(MACDEC_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(MACDEC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
