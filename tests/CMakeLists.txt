# C kernel tests: one runner with a name filter.
add_executable(test_kernel c/test_kernel.c)
target_link_libraries(test_kernel PRIVATE cdkernel)
target_include_directories(test_kernel PRIVATE c)
add_test(NAME kernel COMMAND test_kernel)
# The run engine on toy equations with closed-form solutions.
add_executable(test_engine c/test_engine.c)
target_link_libraries(test_engine PRIVATE cdkernel)
target_include_directories(test_engine PRIVATE c)
add_test(NAME engine COMMAND test_engine)
# The design side: ramps, lift crossings and valve timing.
add_executable(test_design c/test_design.c)
target_link_libraries(test_design PRIVATE cdkernel)
target_include_directories(test_design PRIVATE c)
add_test(NAME design COMMAND test_design)

# Allocation-failure injection: the Lua allocator's and the kernel's k-th
# allocation failing, over a build, runs, a sweep and a plot (tests/fuzz/oom.lua).
add_executable(test_oom c/test_oom.c)
target_link_libraries(test_oom PRIVATE cdbind)
add_test(NAME oom COMMAND test_oom ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/oom.lua --full WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(oom PROPERTIES TIMEOUT 600)

# Lua test scripts, run by the built program.
file(GLOB LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_*.lua)
foreach(t ${LUA_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME lua_${name} COMMAND camdyn ${t} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # a part that needs what the machine lacks (gnuplot, root) ends the script with 77 (check.lua's T.skip)
  set_tests_properties(lua_${name} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
# test_between's scans of 100,000 instants take some 170 s under a sanitizer
# (4 s plain): the sanitized builds scan 2,000, the plain build all of them.
if(CAMDYN_SANITIZE OR CAMDYN_TSAN)
  set_tests_properties(lua_test_between PROPERTIES ENVIRONMENT "CAMDYN_TEST_INSTANTS=2000")
endif()

# Every example keeps working.
file(GLOB EXAMPLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.lua)
foreach(e ${EXAMPLES})
  get_filename_component(name ${e} NAME_WE)
  add_test(NAME example_${name} COMMAND camdyn ${e} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# The program's command line, the module, and the REPL on a real pseudo-terminal.
find_program(PYTHON3 python3 REQUIRED)
add_test(NAME program_cli COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_program.py
         $<TARGET_FILE:camdyn> $<TARGET_FILE_DIR:camdyn_module>)
if(CAMDYN_SANITIZE)
  # a stock lua5.4 must load the sanitizer runtime first to dlopen an instrumented module
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE ASAN_LIB
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE UBSAN_LIB
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  set_tests_properties(program_cli PROPERTIES ENVIRONMENT "CAMDYN_MODULE_PRELOAD=${ASAN_LIB}:${UBSAN_LIB}")
endif()
if(CAMDYN_TEST_HOOKS)   # (camdyn itself built with the test hooks)
  set_property(TEST program_cli APPEND PROPERTY ENVIRONMENT "CAMDYN_TEST_HOOKS=1")
endif()
# Every lua_pushfstring-style format in the sources is one Lua understands.
add_test(NAME lint_fstring COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_fstring.py ${CMAKE_SOURCE_DIR}/src)
# The safety checks again in a stock lua5.4 that loads the module.
find_program(LUA54 lua5.4)
if(LUA54)
  add_test(NAME module_safety COMMAND ${LUA54} -e "package.cpath = '$<TARGET_FILE_DIR:camdyn_module>/?.so;' .. package.cpath"
           ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_safety.lua WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(CAMDYN_SANITIZE)
    set_tests_properties(module_safety PROPERTIES ENVIRONMENT "LD_PRELOAD=${ASAN_LIB}:${UBSAN_LIB}")
  endif()
  # the module's public names are the program's: the documented ones only
  add_test(NAME module_public_names COMMAND ${LUA54} -e "package.cpath = '$<TARGET_FILE_DIR:camdyn_module>/?.so;' .. package.cpath"
           ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_public_names.lua WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(CAMDYN_SANITIZE)
    set_tests_properties(module_public_names PROPERTIES ENVIRONMENT "LD_PRELOAD=${ASAN_LIB}:${UBSAN_LIB}")
  endif()
endif()
# The REPL on a pseudo-terminal, for each line editor the suite builds:
# camdyn's own (CAMDYN_LINE_EDITOR) and, beside a readline build, a second
# program on libedit (camdyn_libedit) when libedit-dev is there. The oom group
# needs the test hooks (camdyn._fail_allocations), which only test programs
# have (camdyn_hooks; CAMDYN_TEST_HOOKS=ON puts them in camdyn itself). A
# test a backend cannot run (readline's vi mode, its bracketed paste) says
# SKIP and exits 77. To keep the suite quick the second editor runs the
# tests that exercise the editor; CAMDYN_TEST_ALL_EDITORS=ON runs the rest
# (the lessons, the tutorial, out of memory) on it too.
option(CAMDYN_TEST_ALL_EDITORS "Run every REPL test on each line editor the suite builds" OFF)
set(REPL_EDITORS "")
if(NOT CAMDYN_LINE_EDITOR STREQUAL "none")
  list(APPEND REPL_EDITORS ${CAMDYN_LINE_EDITOR})
  set(REPL_EXE_${CAMDYN_LINE_EDITOR} $<TARGET_FILE:camdyn>)
  if(CAMDYN_TEST_HOOKS)
    set(REPL_HOOKS_${CAMDYN_LINE_EDITOR} $<TARGET_FILE:camdyn>)
  else()
    camdyn_program(camdyn_hooks EDITOR ${CAMDYN_LINE_EDITOR} TEST_HOOKS)
    set(REPL_HOOKS_${CAMDYN_LINE_EDITOR} $<TARGET_FILE:camdyn_hooks>)
  endif()
endif()
pkg_check_modules(LIBEDIT_FOR_TESTS QUIET libedit)
if(CAMDYN_LINE_EDITOR STREQUAL "readline" AND LIBEDIT_FOR_TESTS_FOUND)
  camdyn_program(camdyn_libedit EDITOR libedit TEST_HOOKS)
  list(APPEND REPL_EDITORS libedit)
  set(REPL_EXE_libedit $<TARGET_FILE:camdyn_libedit>)
  set(REPL_HOOKS_libedit $<TARGET_FILE:camdyn_libedit>)
endif()
foreach(ed ${REPL_EDITORS})
  if(ed STREQUAL CAMDYN_LINE_EDITOR)
    set(sfx "")
  else()
    set(sfx "_${ed}")
  endif()
  set(exe ${REPL_EXE_${ed}})
  set(all ${CAMDYN_TEST_ALL_EDITORS})
  if(ed STREQUAL CAMDYN_LINE_EDITOR)
    set(all ON)
  endif()
  set(tests "")
  add_test(NAME repl_pty${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl.py ${exe})
  add_test(NAME repl_trust${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_trust.py ${exe})
  list(APPEND tests repl_pty${sfx} repl_trust${sfx})
  foreach(group ctrl_c exit history readline)
    add_test(NAME repl_safety_${group}${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_safety.py
             ${exe} ${group})
    list(APPEND tests repl_safety_${group}${sfx})
  endforeach()
  if(all)
    add_test(NAME lesson_pty${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_lesson_pty.py ${exe})
    # long output paged at the REPL on a sized terminal, never elsewhere
    add_test(NAME repl_pager${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_pager.py ${exe})
    add_test(NAME repl_safety_oom${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_safety.py
             ${REPL_HOOKS_${ed}} oom)
    # docs/tutorial.md typed into camdyn on an 80-column pseudo-terminal: every
    # command runs, every output shown is what camdyn prints.
    add_test(NAME tutorial${sfx} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_tutorial.py
             ${exe} ${CMAKE_SOURCE_DIR})
    list(APPEND tests lesson_pty${sfx} repl_pager${sfx} repl_safety_oom${sfx} tutorial${sfx})
  endif()
  if(ed STREQUAL CAMDYN_LINE_EDITOR)
    # a short, seeded run of the REPL input fuzzer (make fuzz-repl runs it long, with fresh seeds)
    add_test(NAME repl_fuzz COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_fuzz.py ${exe}
             --seconds 8 --seed 1)
    list(APPEND tests repl_fuzz)
  endif()
  set_tests_properties(${tests} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
# camdyn defines none of the line-editing libraries' names (its own objects).
add_test(NAME repl_no_editor_symbols COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_no_editor_symbols.py
         "$<TARGET_OBJECTS:camdyn>")
set_tests_properties(repl_no_editor_symbols PROPERTIES SKIP_RETURN_CODE 77)
if(TARGET camdyn_libedit)
  add_test(NAME repl_no_editor_symbols_libedit COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_no_editor_symbols.py
           "$<TARGET_OBJECTS:camdyn_libedit>")
  set_tests_properties(repl_no_editor_symbols_libedit PROPERTIES SKIP_RETURN_CODE 77)
endif()
# The plain line editor (no library): one program, a few REPL cases.
if(CAMDYN_LINE_EDITOR STREQUAL "none")
  add_test(NAME repl_plain COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_plain.py $<TARGET_FILE:camdyn>)
else()
  camdyn_program(camdyn_plain EDITOR none)
  add_test(NAME repl_plain COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_plain.py $<TARGET_FILE:camdyn_plain>)
endif()

# The man page renders cleanly, covers every option, and is installed.
add_test(NAME man_page COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_man.py
         $<TARGET_FILE:camdyn> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(man_page PROPERTIES SKIP_RETURN_CODE 77)   # man not installed

# The documented shard commands (GNU parallel, Slurm, CAMDYN_SHARD, the merge), run as written.
add_test(NAME docs_shards COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_shards.py
         $<TARGET_FILE:camdyn> ${CMAKE_SOURCE_DIR})

# cmake --install puts the language server's definitions where docs/guide.md says.
add_test(NAME luals_install COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_luals_install.py
         ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})

# `luarocks make` builds and installs the module (docs/manual.md); a separate release build.
add_test(NAME luarocks_make COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_rockspec.py ${CMAKE_SOURCE_DIR})

# The Lua-API fuzzer (tests/fuzz/fuzz.lua): a short seeded run of a fixed
# number of steps (the same work on any machine, plain or sanitized: a count,
# not a time box); `make fuzz SECONDS=600` runs a long, time-boxed campaign.
# No call is a finding for its time alone here (a run may legitimately work up
# to its step limit, and the machine may be loaded): a hang is CTest's TIMEOUT.
add_test(NAME fuzz_api COMMAND camdyn ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz.lua --seed 1 --calls 2000
         --log ${CMAKE_CURRENT_BINARY_DIR}/fuzz-1.log --quiet WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz_api PROPERTIES ENVIRONMENT
  "CAMDYN_FUZZ_DIR=${CMAKE_CURRENT_BINARY_DIR};XDG_STATE_HOME=${CMAKE_CURRENT_BINARY_DIR}/fuzz-state" TIMEOUT 300)
if(LUA54)
  # the same in a stock lua5.4 with the module, briefly
  add_test(NAME fuzz_module COMMAND ${LUA54} -e "package.cpath = '$<TARGET_FILE_DIR:camdyn_module>/?.so;' .. package.cpath"
           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz.lua --seed 2 --calls 1500 --log ${CMAKE_CURRENT_BINARY_DIR}/fuzz-2.log --quiet
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(fuzz_module_env "CAMDYN_FUZZ_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  if(CAMDYN_SANITIZE)
    list(APPEND fuzz_module_env "LD_PRELOAD=${ASAN_LIB}:${UBSAN_LIB}")
  endif()
  set_tests_properties(fuzz_module PROPERTIES ENVIRONMENT "${fuzz_module_env}" TIMEOUT 120)
endif()

# A test the machine cannot run is reported as skipped, never left out
# silently: these stand in for the ones above when what they need is missing.
function(camdyn_skipped_test name why)
  add_test(NAME ${name} COMMAND ${PYTHON3} -c "print('SKIP: ${why}'); raise SystemExit(77)")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()
if(NOT LUA54)
  foreach(name module_safety module_public_names fuzz_module)
    camdyn_skipped_test(${name} "lua5.4 not installed: the module in a stock Lua not tested")
  endforeach()
endif()
if(NOT CAMDYN_READLINE)
  camdyn_skipped_test(tutorial "built without readline: the tutorial on a pseudo-terminal not tested")
endif()
