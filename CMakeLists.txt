cmake_minimum_required(VERSION 3.16)
project(camdyn VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# The REPL's line editor (src/app/lineedit.h): GNU readline, libedit's
# readline compatibility, or none (plain lines). CAMDYN_READLINE=OFF, the old
# switch, still means none.
set(CAMDYN_LINE_EDITOR "readline" CACHE STRING "The REPL's line editor: readline, libedit or none")
set_property(CACHE CAMDYN_LINE_EDITOR PROPERTY STRINGS readline libedit none)
option(CAMDYN_READLINE "Use a line editor in the REPL (OFF: CAMDYN_LINE_EDITOR=none)" ON)
if(NOT CAMDYN_READLINE)
  set(CAMDYN_LINE_EDITOR none)
endif()
# Test-only hooks (camdyn._fail_allocations): never in a production build.
option(CAMDYN_TEST_HOOKS "Build camdyn with the suite's test hooks" OFF)
option(CAMDYN_SANITIZE "Build with -fsanitize=address,undefined" OFF)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
# NLopt (Debian libnlopt-dev): COBYLA for camdyn.optimize, bounds and constraints (cd_optimize.h says why)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
add_compile_definitions(_POSIX_C_SOURCE=200809L CAMDYN_VERSION="${PROJECT_VERSION}")
option(CAMDYN_TSAN "Build with -fsanitize=thread (make tsan)" OFF)
option(CAMDYN_COVERAGE "Build with gcov instrumentation (make coverage)" OFF)
if(CAMDYN_SANITIZE AND CAMDYN_TSAN)
  message(FATAL_ERROR "CAMDYN_SANITIZE (ASan) and CAMDYN_TSAN cannot be combined: use two build directories")
endif()
if(CAMDYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CAMDYN_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(CAMDYN_COVERAGE)
  add_compile_options(--coverage -O0)
  add_link_options(--coverage)
endif()

# --- the Lua-side library, docs/ and lessons/, embedded so one binary runs anywhere
file(GLOB CAMDYN_LUA_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lua/*.lua)
file(GLOB CAMDYN_DOC_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/*.md)
file(GLOB CAMDYN_LESSON_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lessons/*.lua)
set(EMBED_C ${CMAKE_BINARY_DIR}/embedded.c)
string(REPLACE ";" "|" EMBED_LUA "${CAMDYN_LUA_FILES}")
string(REPLACE ";" "|" EMBED_DOC "${CAMDYN_DOC_FILES}")
string(REPLACE ";" "|" EMBED_LESSON "${CAMDYN_LESSON_FILES}")
add_custom_command(
  OUTPUT ${EMBED_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBED_C} "-DLUA_FILES=${EMBED_LUA}" "-DDOC_FILES=${EMBED_DOC}"
          "-DLESSON_FILES=${EMBED_LESSON}" -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CAMDYN_LUA_FILES} ${CAMDYN_DOC_FILES} ${CAMDYN_LESSON_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding lua/, docs/ and lessons/" VERBATIM)

# --- kernel: pure C11 + libm + GSL (+ NLopt), knows nothing of Lua -------------------------
file(GLOB KERNEL_SRC CONFIGURE_DEPENDS src/kernel/*.c)
add_library(cdkernel STATIC ${KERNEL_SRC})
target_include_directories(cdkernel PUBLIC src/kernel)
target_link_libraries(cdkernel PUBLIC PkgConfig::GSL PkgConfig::NLOPT Threads::Threads m)
set_target_properties(cdkernel PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The integration loop crosses kernel files (train -> cam -> law): let the
# optimizer inline across them in optimized builds.
include(CheckIPOSupported)
check_ipo_supported(RESULT CAMDYN_IPO OUTPUT ipo_msg LANGUAGES C)
if(CAMDYN_IPO AND NOT CAMDYN_SANITIZE AND NOT CAMDYN_TSAN AND NOT CAMDYN_COVERAGE AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_target_properties(cdkernel PROPERTIES INTERPROCEDURAL_OPTIMIZATION ON)
endif()

# --- bindings: luaopen_camdyn, one file per userdata type ------------------------
file(GLOB BIND_SRC CONFIGURE_DEPENDS src/bind/*.c)
list(REMOVE_ITEM BIND_SRC ${CMAKE_SOURCE_DIR}/src/bind/module.c)
add_library(cdbind STATIC ${BIND_SRC} ${EMBED_C})
target_include_directories(cdbind PUBLIC src/bind)
target_link_libraries(cdbind PUBLIC cdkernel PkgConfig::LUA)
set_target_properties(cdbind PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- the camdyn program ----------------------------------------------------------
# camdyn_program(target EDITOR readline|libedit|none [TEST_HOOKS]): the program
# with one line-editor backend; the suite builds a second one on libedit.
set(CAMDYN_APP_DIR ${CMAKE_SOURCE_DIR}/src/app)
set(CAMDYN_APP_SRC ${CAMDYN_APP_DIR}/main.c ${CAMDYN_APP_DIR}/interrupt.c ${CAMDYN_APP_DIR}/repl.c ${CAMDYN_APP_DIR}/history.c)
function(camdyn_program target)
  cmake_parse_arguments(P "TEST_HOOKS" "EDITOR" "" ${ARGN})
  if(P_EDITOR STREQUAL "none")
    add_executable(${target} ${CAMDYN_APP_SRC} ${CAMDYN_APP_DIR}/le_plain.c)
  else()
    add_executable(${target} ${CAMDYN_APP_SRC} ${CAMDYN_APP_DIR}/le_readline.c)
  endif()
  target_link_libraries(${target} PRIVATE cdbind)
  if(P_EDITOR STREQUAL "readline")
    find_path(READLINE_INCLUDE_DIR readline/readline.h REQUIRED)
    find_library(READLINE_LIB readline REQUIRED)
    target_include_directories(${target} BEFORE PRIVATE ${READLINE_INCLUDE_DIR})
    target_link_libraries(${target} PRIVATE ${READLINE_LIB} ${READLINE_EXTRA_LIBS})
  elseif(P_EDITOR STREQUAL "libedit")
    pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)
    target_compile_definitions(${target} PRIVATE CAMDYN_LIBEDIT=1)
    target_link_libraries(${target} PRIVATE PkgConfig::LIBEDIT)
  elseif(NOT P_EDITOR STREQUAL "none")
    message(FATAL_ERROR "CAMDYN_LINE_EDITOR must be readline, libedit or none (got '${P_EDITOR}')")
  endif()
  if(P_TEST_HOOKS)
    target_compile_definitions(${target} PRIVATE CAMDYN_TEST_HOOKS=1)
  endif()
endfunction()
if(CAMDYN_TEST_HOOKS)
  camdyn_program(camdyn EDITOR ${CAMDYN_LINE_EDITOR} TEST_HOOKS)
else()
  camdyn_program(camdyn EDITOR ${CAMDYN_LINE_EDITOR})
endif()

# --- the camdyn Lua C module: require "camdyn" from a stock lua5.4 --------------
add_library(camdyn_module MODULE src/bind/module.c)
target_link_libraries(camdyn_module PRIVATE cdbind)
set_target_properties(camdyn_module PROPERTIES OUTPUT_NAME camdyn PREFIX "")

# --- benchmarks (run on demand: make bench) --------------------------------------
# the compliant valve train written out by hand against GSL (bench_compliant.lua)
add_executable(bench_compliant EXCLUDE_FROM_ALL bench/bench_compliant.c)
target_link_libraries(bench_compliant PRIVATE PkgConfig::GSL m)
add_executable(bench_handc EXCLUDE_FROM_ALL bench/handc.c)
target_link_libraries(bench_handc PRIVATE PkgConfig::GSL m)
# the run engine against the per-sample loop it replaced (kept here as the baseline)
add_executable(bench_engine EXCLUDE_FROM_ALL bench/bench_engine.c)
target_link_libraries(bench_engine PRIVATE cdkernel)
# work-precision of the engine against GSL's rk8pd driven straight to T (issue 21)
add_executable(bench_work EXCLUDE_FROM_ALL bench/bench_work.c)
target_link_libraries(bench_work PRIVATE cdkernel)
# the plain C loop of GSL runs a sweep is measured against (bench_sweep.lua)
add_executable(bench_sweep_peer EXCLUDE_FROM_ALL bench/bench_sweep_peer.c)
target_link_libraries(bench_sweep_peer PRIVATE cdkernel Threads::Threads)

# --- install ---------------------------------------------------------------------
include(GNUInstallDirs)
# lib/lua/5.4 under the prefix is on stock Lua's package.cpath (/usr/local/lib/lua/5.4)
set(CAMDYN_LUA_CMOD_DIR "lib/lua/5.4" CACHE STRING "Where the camdyn Lua C module is installed")
set(LUA_CMOD_DIR ${CAMDYN_LUA_CMOD_DIR})
install(TARGETS camdyn RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS camdyn_module LIBRARY DESTINATION ${LUA_CMOD_DIR})
install(FILES ${CAMDYN_DOC_FILES} README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES camdyn.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
# the Lua language server's definitions of the module (an addon: config.json and
# library/, the ---@meta files; docs/guide.md says how to point an editor at it)
install(DIRECTORY luals/camdyn DESTINATION ${CMAKE_INSTALL_DATADIR}/camdyn/luals)

# --- tests -----------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
