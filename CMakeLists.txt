cmake_minimum_required(VERSION 3.25)
project(mndq LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Every dependency comes from Debian packages (deploy/setup.sh installs them).
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(absl REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

enable_testing()
include(GoogleTest)

# mndq_cc_library(NAME n SRCS ... DEPS ...): one component, headers found from the top.
function(mndq_cc_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SRCS})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${ARG_NAME} PRIVATE -Wall -Wextra)
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# mndq_cc_test(NAME n SRCS ... DEPS ... [LABELS ...] [SERIAL]): one gtest binary, tests
# discovered; SERIAL ones run alone (statistical tests whose threads must not compete).
function(mndq_cc_test)
  cmake_parse_arguments(ARG "SERIAL" "NAME" "SRCS;DEPS;LABELS" ${ARGN})
  set(properties RUN_SERIAL FALSE)
  if(ARG_SERIAL)
    set(properties RUN_SERIAL TRUE)
  endif()
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE -Wall -Wextra)
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${ARG_NAME} PRIVATE
    MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MNDQ_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES ${properties})
endfunction()

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(learner)
add_subdirectory(actor)
add_subdirectory(tools)
add_subdirectory(tests)
