cmake_minimum_required(VERSION 3.20)
project(context_anchoring VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(is_top_level OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(is_top_level ON)
endif()

option(CA_BUILD_TESTS "Build the test suite" ${is_top_level})
option(CA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${is_top_level})
option(CA_BUILD_APPS "Build the command-line programs" ${is_top_level})
option(CA_WITH_PCL "Build the parts that need PCL (table extraction, PCD clouds)" ON)
option(CA_BUILD_PYTHON "Build the Python module pgm when pybind11 and Python 3 development files are found" ON)
option(CA_FUZZ "Build the libFuzzer harnesses of tests/fuzz; everything with ASan and UBSan (clang only)" OFF)

if(CA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CA_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=address,undefined -fsanitize=fuzzer-no-link
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(ProjectHelpers)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Boost 1.71 REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Liblinear REQUIRED)  # cmake/FindLiblinear.cmake; anchoring::core's similarity SVM
find_package(Cairo REQUIRED)      # cmake/FindCairo.cmake; anchoring::visual and the evaluation figures
if(CA_WITH_PCL)
  find_package(PCL 1.10 REQUIRED COMPONENTS common io sample_consensus segmentation surface filters)
  # The libraries by file (cmake/FindPCLFiles.cmake); PCL's headers come from PCL_INCLUDE_DIRS.
  set(ca_pcl_components io common segmentation surface sample_consensus search kdtree)
  find_package(PCLFiles REQUIRED COMPONENTS ${ca_pcl_components})
endif()

add_subdirectory(pgm)
add_subdirectory(features)
add_subdirectory(anchoring)

if(CA_BUILD_APPS)
  add_subdirectory(apps)
endif()

set(ca_python_module OFF)
if(CA_BUILD_PYTHON AND NOT CA_FUZZ)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(ca_python_module ON)
    add_subdirectory(python)
    message(STATUS "Python module pgm: ${PROJECT_BINARY_DIR}/python (for ${Python3_EXECUTABLE})")
  else()
    message(WARNING "Python module pgm not built: it needs Python 3 development files and pybind11 "
                    "(Debian: python3-dev pybind11-dev, installed by scripts/setup.sh); "
                    "-DCA_BUILD_PYTHON=OFF silences this")
  endif()
endif()

if(CA_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
elseif(CA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(CA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Installation: the libraries with their headers and exported targets, the
# programs, and two packages (docs/architecture.md):
#   find_package(pgm)        pgm::pgm
#   find_package(anchoring)  anchoring::anchoring, anchoring::<part>, features::features
include(CMakePackageConfigHelpers)
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/pgmConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
configure_package_config_file(
  cmake/pgmConfig.cmake.in ${PROJECT_BINARY_DIR}/pgmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pgm)
install(FILES ${PROJECT_BINARY_DIR}/pgmConfig.cmake ${PROJECT_BINARY_DIR}/pgmConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pgm)
install(EXPORT pgmTargets NAMESPACE pgm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pgm)

set(ca_anchoring_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/anchoring)
string(REPLACE ";" " " ca_pcl_components_spaced "${ca_pcl_components}")
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/anchoringConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
configure_package_config_file(
  cmake/anchoringConfig.cmake.in ${PROJECT_BINARY_DIR}/anchoringConfig.cmake
  INSTALL_DESTINATION ${ca_anchoring_cmake_dir})
install(FILES ${PROJECT_BINARY_DIR}/anchoringConfig.cmake ${PROJECT_BINARY_DIR}/anchoringConfigVersion.cmake
              cmake/FindLiblinear.cmake cmake/FindCairo.cmake cmake/FindPCLFiles.cmake
        DESTINATION ${ca_anchoring_cmake_dir})
install(EXPORT featuresTargets NAMESPACE features:: DESTINATION ${ca_anchoring_cmake_dir})
install(EXPORT anchoringTargets NAMESPACE anchoring:: DESTINATION ${ca_anchoring_cmake_dir})

foreach(program pgm_app anchoring_app)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
