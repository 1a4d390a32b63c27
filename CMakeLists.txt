# hmmotion: one CMakeLists for the pip build (scikit-build-core) and for a plain CMake build (ctest, demos).
# One static library per area (hmmotion_<area>, cmake/HmmotionAreas.cmake), linked in layer order; `hmmotion`
# (alias hmmotion::hmmotion) links them all. Sources are found per area by glob, so a new algorithm needs only its
# .cpp under cpp/src/<area>/, a new binding only bindings/bind_<area>.cpp, a new C++ test only
# tests/cpp/<area>/test_<algo>.cpp. The version comes from pyproject.toml (cmake/HmmotionVersion.cmake).
cmake_minimum_required(VERSION 3.18)
include("${CMAKE_CURRENT_LIST_DIR}/cmake/HmmotionVersion.cmake")
project(hmmotion VERSION ${HMMOTION_VERSION_NUMERIC} LANGUAGES CXX)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(HmmotionAreas)
if(POLICY CMP0167)
  cmake_policy(SET CMP0167 NEW) # Boost comes from its own CMake config (cmeel-boost)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HMMOTION_BUILD_PYTHON "Build the pybind11 module hmmotion._core" ON)
option(HMMOTION_BUILD_TESTS "Build the C++ unit tests (ctest)" ON)
option(HMMOTION_BUILD_DEMOS "Build the standalone C++ demos" ON)
option(HMMOTION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (C++ tests only)" OFF)
option(HMMOTION_TSAN "Build only the concurrency tests of the core and hmm areas under ThreadSanitizer" OFF)

if(HMMOTION_SANITIZE)
  set(HMMOTION_BUILD_PYTHON OFF)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's 16-byte alignment under ASan and then frees through its own header, which
  # mismatches memory that Pinocchio's (uninstrumented) wheel allocated: keep the wheel's convention. Eigen's
  # unaligned-array assertions stay on in this build, so a misaligned allocation would still be caught.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# Never -march=native/-mavx2/-mfma: Pinocchio's wheel is built for the baseline ISA and Eigen's alignment
# ABI must match it (docs/architecture.md). AVX2 code paths use __attribute__((target("avx2,fma"))) per function.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# --- dependencies: all from PyPI wheels under site-packages/cmeel.prefix -------------------------------
if(HMMOTION_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
else()
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
endif()
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import cmeel,sys; sys.stdout.write(cmeel.__path__[0]+'.prefix')"
                OUTPUT_VARIABLE HMMOTION_CMEEL_PREFIX RESULT_VARIABLE _cmeel_rc ERROR_QUIET)
if(_cmeel_rc EQUAL 0 AND EXISTS "${HMMOTION_CMEEL_PREFIX}")
  list(APPEND CMAKE_PREFIX_PATH "${HMMOTION_CMEEL_PREFIX}")
  message(STATUS "hmmotion: cmeel prefix ${HMMOTION_CMEEL_PREFIX}")
else()
  message(STATUS "hmmotion: no cmeel prefix next to ${Python_EXECUTABLE}; relying on CMAKE_PREFIX_PATH")
endif()

if(HMMOTION_TSAN)
  # ThreadSanitizer over the code that runs without the GIL in many threads at once: core + hmm, built from source
  # (the rest of the library links Pinocchio, whose wheel is not instrumented); tests/cpp/*/test_threads.cpp only
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  find_package(Eigen3 3.4 REQUIRED CONFIG)
  set(Boost_NO_WARN_NEW_VERSIONS ON)
  find_package(Boost 1.80 REQUIRED CONFIG COMPONENTS unit_test_framework)
  find_package(Threads REQUIRED)
  hmmotion_add_area(core PUBLIC_LINK Eigen3::Eigen Threads::Threads)
  hmmotion_add_area(hmm SOURCES_BY_NAME DEPENDS core)
  set_property(SOURCE "${PROJECT_SOURCE_DIR}/cpp/src/core/version.cpp" APPEND
               PROPERTY COMPILE_DEFINITIONS HMMOTION_VERSION="${HMMOTION_VERSION}")
  enable_testing()
  file(GLOB_RECURSE _tsan_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/cpp/*/test_threads.cpp")
  foreach(_src IN LISTS _tsan_tests)
    get_filename_component(_dir "${_src}" DIRECTORY)
    get_filename_component(_area "${_dir}" NAME)
    add_executable(tsan_${_area}_threads "${_src}")
    target_link_libraries(tsan_${_area}_threads PRIVATE hmmotion_hmm Boost::unit_test_framework)
    target_compile_definitions(tsan_${_area}_threads PRIVATE BOOST_TEST_DYN_LINK)
    add_test(NAME tsan/${_area}/threads COMMAND tsan_${_area}_threads)
    set_tests_properties(tsan/${_area}/threads PROPERTIES TIMEOUT 600)
  endforeach()
  return()
endif()

find_package(Eigen3 3.4 REQUIRED CONFIG)
set(Boost_NO_WARN_NEW_VERSIONS ON)
set(_boost_components json)
if(HMMOTION_BUILD_TESTS)
  list(APPEND _boost_components unit_test_framework)
endif()
find_package(Boost 1.80 REQUIRED CONFIG COMPONENTS ${_boost_components})
find_package(pinocchio CONFIG REQUIRED)
find_package(Threads REQUIRED)
# constrained IK (cpp/src/ik/): ProxQP, header-only from the libproxsuite wheel; its config also looks for SIMDe's
# headers (cmeel-simde), used only by its vectorised target, which hmmotion does not link
find_package(proxsuite 0.7 REQUIRED CONFIG)

# --- the library: one target per area, in layer order (an area uses only the areas above it in this list) ---
# The DEPENDS lists are the real include graph; docs/architecture.md has the table of areas.
hmmotion_add_area(core PUBLIC_LINK Eigen3::Eigen Threads::Threads)
hmmotion_add_area(hmm SOURCES_BY_NAME DEPENDS core)
hmmotion_add_area(trajectory DEPENDS core)
hmmotion_add_area(frames DEPENDS core)
hmmotion_add_area(learning DEPENDS core hmm trajectory)
hmmotion_add_area(robot DEPENDS core PUBLIC_LINK pinocchio::pinocchio_default pinocchio::pinocchio_parsers)
hmmotion_add_area(control DEPENDS core hmm robot)
# ProxQP is header-only and used only inside cpp/src/ik/: not part of the installed interface
hmmotion_add_area(ik DEPENDS core robot PRIVATE_LINK $<BUILD_INTERFACE:proxsuite::proxsuite>)
# seed 002 sec. 4.3.1 markerless motion capture: its own 8-hinge chain (no Pinocchio pass per particle; equal to the
# robot layer on the URDF hmmotion.perception.upper_body_urdf writes, tests/python/test_perception.py)
hmmotion_add_area(perception DEPENDS core)
hmmotion_add_area(io DEPENDS core hmm PUBLIC_LINK Boost::json)
# the version string reaches only version.cpp, so a version bump recompiles one file
set_property(SOURCE "${PROJECT_SOURCE_DIR}/cpp/src/core/version.cpp" APPEND
             PROPERTY COMPILE_DEFINITIONS HMMOTION_VERSION="${HMMOTION_VERSION}")

hmmotion_check_layers()

# the umbrella target: every area, and cpp/include (the tests, demos and the module see every public header)
add_library(hmmotion INTERFACE)
add_library(hmmotion::hmmotion ALIAS hmmotion)
target_include_directories(hmmotion INTERFACE "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>"
                                              "$<INSTALL_INTERFACE:include>")
get_property(HMMOTION_AREAS GLOBAL PROPERTY HMMOTION_AREAS)
foreach(_area IN LISTS HMMOTION_AREAS)
  target_link_libraries(hmmotion INTERFACE hmmotion_${_area})
endforeach()
target_link_libraries(hmmotion INTERFACE Eigen3::Eigen Boost::json Threads::Threads pinocchio::pinocchio_default
                                         pinocchio::pinocchio_parsers)

# --- the Python module -------------------------------------------------------------------------------
if(HMMOTION_BUILD_PYTHON)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir OUTPUT_VARIABLE _pybind11_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _pb_rc)
  if(_pb_rc EQUAL 0)
    list(APPEND CMAKE_PREFIX_PATH "${_pybind11_dir}")
  endif()
  # pybind11 adds -flto unless this is set: the hot code lives in the static library (no LTO), so LTO of the
  # module only lengthens the link of the Pinocchio-heavy objects
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
  find_package(pybind11 CONFIG REQUIRED)

  # bindings/bind_<area>.cpp each define `void hmmotion_bind_<area>(pybind11::module_&)`; the module
  # source calling them all is generated, "core" first (it registers the exception types).
  file(GLOB HMMOTION_BIND_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/bindings/bind_*.cpp")
  list(SORT HMMOTION_BIND_SOURCES)
  set(_decls "")
  set(_calls "")
  foreach(_src IN LISTS HMMOTION_BIND_SOURCES)
    get_filename_component(_name "${_src}" NAME_WE)
    string(REGEX REPLACE "^bind_" "" _area "${_name}")
    string(APPEND _decls "void hmmotion_bind_${_area}(pybind11::module_& m);\n")
    if(_area STREQUAL "core")
      set(_calls "  hmmotion_bind_core(m);\n${_calls}")
    else()
      string(APPEND _calls "  hmmotion_bind_${_area}(m);\n")
    endif()
  endforeach()
  configure_file("${PROJECT_SOURCE_DIR}/bindings/module.cpp.in" "${PROJECT_BINARY_DIR}/generated/module.cpp" @ONLY)

  pybind11_add_module(_core MODULE "${PROJECT_BINARY_DIR}/generated/module.cpp" ${HMMOTION_BIND_SOURCES})
  target_include_directories(_core PRIVATE "${PROJECT_SOURCE_DIR}/bindings")
  target_link_libraries(_core PRIVATE hmmotion)
  hmmotion_strict_warnings(_core)
  # bind the library's calls to its own functions inside the module (direct calls, not through the PLT: the
  # per-frame kernel calls of training cost ~4% of a fit otherwise, measured on the LOO benchmark)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(_core PRIVATE "LINKER:-Bsymbolic-functions")
  endif()
  # The wheel's libraries live in site-packages/cmeel.prefix; hmmotion/_core.so sits one level below.
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../cmeel.prefix/lib64"
                                         BUILD_WITH_INSTALL_RPATH OFF)
  # the wheel installs only this component (pyproject.toml: install.components); the C++ package is "dev"
  install(TARGETS _core LIBRARY DESTINATION hmmotion COMPONENT python)
endif()

# --- C++ tests: tests/cpp/<area>/test_<algo>.cpp, one executable each -------------------------------
if(HMMOTION_BUILD_TESTS)
  enable_testing()
  file(GLOB_RECURSE HMMOTION_TEST_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/cpp/*/test_*.cpp")
  foreach(_src IN LISTS HMMOTION_TEST_SOURCES)
    get_filename_component(_name "${_src}" NAME_WE)
    get_filename_component(_dir "${_src}" DIRECTORY)
    get_filename_component(_area "${_dir}" NAME)
    set(_target "cpp_${_area}_${_name}")
    add_executable(${_target} "${_src}")
    target_link_libraries(${_target} PRIVATE hmmotion Boost::unit_test_framework)
    hmmotion_strict_warnings(${_target})
    target_compile_definitions(${_target} PRIVATE BOOST_TEST_DYN_LINK HMMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  HMMOTION_CMEEL_PREFIX="${HMMOTION_CMEEL_PREFIX}")
    add_test(NAME ${_area}/${_name} COMMAND ${_target})
    set_tests_properties(${_area}/${_name} PROPERTIES TIMEOUT 600)
  endforeach()
endif()

# --- standalone demos: cpp/demos/<name>.cpp -> hmmotion_<name> -------------------------------------
if(HMMOTION_BUILD_DEMOS)
  include(GNUInstallDirs)
  file(GLOB HMMOTION_DEMO_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/cpp/demos/*.cpp")
  foreach(_src IN LISTS HMMOTION_DEMO_SOURCES)
    get_filename_component(_name "${_src}" NAME_WE)
    add_executable(hmmotion_${_name} "${_src}")
    target_link_libraries(hmmotion_${_name} PRIVATE hmmotion)
    hmmotion_strict_warnings(hmmotion_${_name})
    target_compile_definitions(hmmotion_${_name} PRIVATE HMMOTION_CMEEL_PREFIX="${HMMOTION_CMEEL_PREFIX}")
    # `cmake --install <build> --component demos --prefix <prefix>` puts them in <prefix>/bin, keeping the
    # run-time path to the cmeel libraries (Pinocchio, Boost) they were linked against
    set_target_properties(hmmotion_${_name} PROPERTIES INSTALL_RPATH "${HMMOTION_CMEEL_PREFIX}/lib"
                                                       INSTALL_RPATH_USE_LINK_PATH TRUE)
    install(TARGETS hmmotion_${_name} RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT demos)
  endforeach()
endif()

# --- optional KDL backend (robot layer, cpp/src/robot/kdl/): Debian's liborocos-kdl-dev ------------------------
# When orocos_kdl is found, the KDL sources compile for real and HMMOTION_HAS_KDL is defined for everything that
# links hmmotion; otherwise they compile to a stub that says how to get it, and the KDL test reports "skipped"
# (exit code 77). Only KDL's headers and library are used: its CMake config would also add the system Eigen's
# include folder, which must not shadow the cmeel Eigen that Pinocchio was built with.
option(HMMOTION_WITH_KDL "Build the optional KDL robot backend when liborocos-kdl-dev is installed" ON)
if(HMMOTION_WITH_KDL)
  find_package(orocos_kdl CONFIG QUIET)
  find_library(HMMOTION_KDL_LIBRARY NAMES orocos-kdl)
  find_path(HMMOTION_KDL_INCLUDE_DIR NAMES kdl/chainidsolver_recursive_newton_euler.hpp)
endif()
if(HMMOTION_WITH_KDL AND orocos_kdl_FOUND AND HMMOTION_KDL_LIBRARY AND HMMOTION_KDL_INCLUDE_DIR)
  message(STATUS "hmmotion: KDL backend ON (${HMMOTION_KDL_LIBRARY}, orocos_kdl ${orocos_kdl_VERSION})")
  target_compile_definitions(hmmotion_robot PUBLIC HMMOTION_HAS_KDL)
  target_include_directories(hmmotion_robot SYSTEM PRIVATE "${HMMOTION_KDL_INCLUDE_DIR}")
  target_link_libraries(hmmotion_robot PUBLIC "${HMMOTION_KDL_LIBRARY}")
else()
  message(STATUS "hmmotion: KDL backend OFF (apt-get install liborocos-kdl-dev to build it)")
endif()
if(HMMOTION_BUILD_TESTS AND TEST robot/test_kdl)
  set_tests_properties(robot/test_kdl PROPERTIES SKIP_RETURN_CODE 77)
endif()

# --- the layer rule as a test (re-checks the #include lines without a re-configure) -------------------------
if(HMMOTION_BUILD_TESTS)
  add_test(NAME layers/includes COMMAND "${CMAKE_COMMAND}" -DRULES=${PROJECT_BINARY_DIR}/hmmotion_layers.cmake -P
                                        "${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake")
  # and the build itself refuses an include of a higher layer: hmm's include path has no robot headers
  add_test(NAME layers/higher_include_fails
           COMMAND "${CMAKE_CXX_COMPILER}" -fsyntax-only -I${PROJECT_BINARY_DIR}/include/hmm
                   "${PROJECT_SOURCE_DIR}/tests/cmake/higher_layer_include.cpp")
  set_tests_properties(layers/higher_include_fails PROPERTIES PASS_REGULAR_EXPRESSION
                                                              "hmmotion/robot/robot.hpp: No such file")
endif()

# --- the installable C++ package (component "dev"; the wheel installs only "python") --------------------------
#   cmake --install <build> --component dev --prefix <prefix>, then find_package(hmmotion CONFIG) and link
#   hmmotion::hmmotion (or one area, hmmotion::<area>). The dependencies come from the same cmeel prefix.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(HMMOTION_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/hmmotion")
install(
  DIRECTORY "${PROJECT_SOURCE_DIR}/cpp/include/hmmotion"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
  COMPONENT dev
  FILES_MATCHING
  PATTERN "*.hpp"
  PATTERN "*.h")
set(_installed_targets hmmotion)
foreach(_area IN LISTS HMMOTION_AREAS)
  list(APPEND _installed_targets hmmotion_${_area})
endforeach()
install(
  TARGETS ${_installed_targets}
  EXPORT hmmotionTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT dev
  INCLUDES
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(EXPORT hmmotionTargets NAMESPACE hmmotion:: DESTINATION "${HMMOTION_INSTALL_CMAKEDIR}" COMPONENT dev)
configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/hmmotionConfig.cmake.in" "${PROJECT_BINARY_DIR}/hmmotionConfig.cmake"
  INSTALL_DESTINATION "${HMMOTION_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/hmmotionConfigVersion.cmake" VERSION ${HMMOTION_VERSION_NUMERIC}
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/hmmotionConfig.cmake" "${PROJECT_BINARY_DIR}/hmmotionConfigVersion.cmake"
        DESTINATION "${HMMOTION_INSTALL_CMAKEDIR}" COMPONENT dev)

# --- the demos install into a prefix and run from there (README: cmake --install ... --component demos) ------------
if(HMMOTION_BUILD_TESTS AND HMMOTION_BUILD_DEMOS AND NOT HMMOTION_SANITIZE)
  add_test(
    NAME demos/install
    COMMAND
      sh -c
      "\"${CMAKE_COMMAND}\" --install \"${PROJECT_BINARY_DIR}\" --component demos --prefix \
\"${PROJECT_BINARY_DIR}/demos-prefix\" > /dev/null && \"${PROJECT_BINARY_DIR}/demos-prefix/bin/hmmotion_hmm_train\" --help"
  )
  set_tests_properties(demos/install PROPERTIES PASS_REGULAR_EXPRESSION "usage: hmmotion_hmm_train")
endif()

# --- a downstream project against the installed package (tests/cmake/downstream/) ----------------------------
# Installs this build (no rebuild of the library) into <build>/downstream/prefix, then configures, builds and runs
# a tiny find_package(hmmotion) project with the same compiler and launcher.
if(HMMOTION_BUILD_TESTS AND NOT HMMOTION_SANITIZE)
  add_test(
    NAME cmake/downstream
    COMMAND
      "${CMAKE_COMMAND}" -DHMMOTION_BUILD_DIR=${PROJECT_BINARY_DIR} -DHMMOTION_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DCMEEL_PREFIX=${HMMOTION_CMEEL_PREFIX} -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
      -DGENERATOR=${CMAKE_GENERATOR} -DVERSION=${HMMOTION_VERSION} -DWERROR=${HMMOTION_WERROR} -P
      "${PROJECT_SOURCE_DIR}/tests/cmake/run_downstream.cmake")
  set_tests_properties(cmake/downstream PROPERTIES TIMEOUT 300)
endif()
