cmake_minimum_required(VERSION 3.25)
project(mndq LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The static libraries also go into the Python module (python/), a shared object: every target
# is position-independent. -fno-semantic-interposition keeps gcc inlining the libraries' own
# global functions as it does without -fPIC (nothing interposes them: they are linked
# statically).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()

# Sanitizer builds (deploy/test.sh): MNDQ_SANITIZE=address,undefined (build-asan/) or thread
# (build-tsan/). Applied to every target of the project, generated code included: ASan's
# container annotations and TSan's happens-before need every translation unit instrumented
# alike, so this is the one directory-wide switch. UBSan findings abort (no recovery), so a
# finding fails the test that hit it.
set(MNDQ_SANITIZE "" CACHE STRING "sanitizers for every target: address,undefined or thread")
# libFuzzer targets in tests/fuzz (build-fuzz/): needs CMAKE_C_COMPILER=clang and
# CMAKE_CXX_COMPILER=clang++; the project's code gets coverage instrumentation, the targets
# -fsanitize=fuzzer, and everything ASan+UBSan unless MNDQ_SANITIZE says otherwise.
option(MNDQ_FUZZ "build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(MNDQ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MNDQ_FUZZ=ON needs -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT MNDQ_SANITIZE)
    set(MNDQ_SANITIZE address,undefined)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(MNDQ_SANITIZE)
  # -O1 -g1 (line tables): what the sanitizers' documentation advises for usable stack traces
  # at a tolerable speed, and cheaper to compile on CI's 2 cores than -O3 with full -g.
  add_compile_options(-fsanitize=${MNDQ_SANITIZE} -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=${MNDQ_SANITIZE})
  if(MNDQ_SANITIZE MATCHES "undefined")
    # gcc's "undefined" leaves out float-cast-overflow (a double too large for an int).
    add_compile_options(-fsanitize=float-cast-overflow -fno-sanitize-recover=all)
  endif()
endif()

# Every dependency comes from Debian packages (deploy/setup.sh installs them).
find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(absl REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# mndq_dashboard's HTTP server: Debian's cpp-httplib, a compiled library with a pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

include(GNUInstallDirs)
enable_testing()
include(GoogleTest)

# Every target of the project compiles with -Wall -Wextra; MNDQ_WERROR (on by default, and in
# every build deploy/test.sh makes) turns warnings into errors. Generated code (protobuf, idlc)
# is left alone: its targets do not use these helpers.
option(MNDQ_WERROR "treat warnings as errors in the project's own targets" ON)
set(MNDQ_WARNINGS -Wall -Wextra)
if(MNDQ_WERROR)
  list(APPEND MNDQ_WARNINGS -Werror)
endif()
if(MNDQ_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # gcc's -Wmaybe-uninitialized is known to be wrong under sanitizer instrumentation (its manual
  # says the warning depends on optimization; the ASan build's -O1 made it fire inside
  # libstdc++'s std::function for std::regex). The normal build keeps it.
  list(APPEND MNDQ_WARNINGS -Wno-maybe-uninitialized)
endif()

# mndq_cc_library(NAME n SRCS ... DEPS ...): one component, headers found from the top.
function(mndq_cc_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SRCS})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${ARG_NAME} PRIVATE ${MNDQ_WARNINGS})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# mndq_cc_binary(NAME n SRCS ... DEPS ... [INSTALL]): one program in bin/; INSTALL ones are
# installed (cmake --install, the .deb) beside the data they find in ../share/mndq.
function(mndq_cc_binary)
  cmake_parse_arguments(ARG "INSTALL" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${MNDQ_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  if(ARG_INSTALL)
    install(TARGETS ${ARG_NAME} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

# mndq_cc_test(NAME n SRCS ... DEPS ... [LABELS ...] [SERIAL]): one gtest binary, tests
# discovered; SERIAL ones run alone (statistical tests whose threads must not compete).
# Tests (never installed binaries) know the source and build trees: MNDQ_SOURCE_DIR and
# MNDQ_BINARY_DIR.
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
  target_compile_options(${ARG_NAME} PRIVATE ${MNDQ_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${ARG_NAME} PRIVATE
    MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MNDQ_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES ${properties})
endfunction()

# The data an installed binary finds at <its folder>/../share/mndq (common/util/data_files.h):
# the Cyclone DDS configurations, the maps and tools/plot.py. The build tree gets the same
# layout as links into the source tree, so build/bin/* and an installed bin/* look alike.
set(MNDQ_DATA_DIR ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/mndq)
file(MAKE_DIRECTORY ${MNDQ_DATA_DIR})
foreach(pair
    "deploy/cyclonedds.xml;cyclonedds.xml" "deploy/cyclonedds-secure.xml;cyclonedds-secure.xml"
    "deploy/cyclonedds-hosts.xml.template;cyclonedds-hosts.xml.template"
    "deploy/maps;maps" "tools/plot.py;plot.py" "tools/dashboard;dashboard")
  list(GET pair 0 from)
  list(GET pair 1 to)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${from} ${MNDQ_DATA_DIR}/${to} SYMBOLIC)
endforeach()
install(FILES deploy/cyclonedds.xml deploy/cyclonedds-secure.xml
              deploy/cyclonedds-hosts.xml.template
        DESTINATION ${CMAKE_INSTALL_DATADIR}/mndq)
install(PROGRAMS tools/plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/mndq)
install(DIRECTORY deploy/maps tools/dashboard DESTINATION ${CMAKE_INSTALL_DATADIR}/mndq)

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(learner)
add_subdirectory(actor)
add_subdirectory(tools)
# The Python module `mndq` (pybind11): not in the sanitizer builds, whose runtimes an
# uninstrumented python3 cannot load.
if(NOT MNDQ_SANITIZE)
  add_subdirectory(python)
endif()
add_subdirectory(tests)
if(MNDQ_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The layering of common/ (common/CMakeLists.txt), checked on every build: an #include that
# breaks it fails the build, naming the file and line.
add_custom_target(check_layering ALL
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_layering.py ${PROJECT_SOURCE_DIR}
  COMMENT "Checking the layering of common/ (tools/check_layering.py)" VERBATIM)

# The .deb (cpack -G DEB): cmake/packaging.cmake.
include(cmake/packaging.cmake)
