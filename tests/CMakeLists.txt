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
if(CAMDYN_READLINE)
  add_test(NAME repl_pty COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl.py $<TARGET_FILE:camdyn>)
  add_test(NAME lesson_pty COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_lesson_pty.py $<TARGET_FILE:camdyn>)
  add_test(NAME repl_trust COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_trust.py $<TARGET_FILE:camdyn>)
  foreach(group ctrl_c exit history oom)
    add_test(NAME repl_safety_${group} COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_safety.py
             $<TARGET_FILE:camdyn> ${group})
  endforeach()
  # a short, seeded run of the REPL input fuzzer (make fuzz runs it long, with fresh seeds)
  add_test(NAME repl_fuzz COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_fuzz.py $<TARGET_FILE:camdyn>
           --seconds 8 --seed 1)
endif()

# The man page renders cleanly, covers every option, and is installed.
add_test(NAME man_page COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_man.py
         $<TARGET_FILE:camdyn> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})

# docs/tutorial.md typed into camdyn on an 80-column pseudo-terminal: every
# command runs, every output shown is what camdyn prints.
if(CAMDYN_READLINE)
  add_test(NAME tutorial COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_tutorial.py
           $<TARGET_FILE:camdyn> ${CMAKE_SOURCE_DIR})
endif()

# The documented shard commands (GNU parallel, Slurm, CAMDYN_SHARD, the merge), run as written.
add_test(NAME docs_shards COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_shards.py
         $<TARGET_FILE:camdyn> ${CMAKE_SOURCE_DIR})

# cmake --install puts the language server's definitions where docs/guide.md says.
add_test(NAME luals_install COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_luals_install.py
         ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})

# `luarocks make` builds and installs the module (docs/manual.md); a separate release build.
add_test(NAME luarocks_make COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_rockspec.py ${CMAKE_SOURCE_DIR})

# The Lua-API fuzzer (tests/fuzz/fuzz.lua): a short seeded run, 20 s in the
# sanitized build and 5 s plain, and at most the 8000 steps checked here (a
# faster machine goes no further); `make fuzz SECONDS=600` runs a long campaign.
# No call is a finding for its time alone here (a run may legitimately work up
# to its step limit, and the machine may be loaded): a hang is CTest's TIMEOUT.
if(CAMDYN_SANITIZE OR CAMDYN_TSAN)
  set(FUZZ_SECONDS 20)
else()
  set(FUZZ_SECONDS 5)
endif()
add_test(NAME fuzz_api COMMAND camdyn ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz.lua --seed 1 --seconds ${FUZZ_SECONDS} --calls 8000
         --log ${CMAKE_CURRENT_BINARY_DIR}/fuzz-1.log --quiet WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz_api PROPERTIES ENVIRONMENT
  "CAMDYN_FUZZ_DIR=${CMAKE_CURRENT_BINARY_DIR};XDG_STATE_HOME=${CMAKE_CURRENT_BINARY_DIR}/fuzz-state" TIMEOUT 300)
if(LUA54)
  # the same in a stock lua5.4 with the module, briefly
  add_test(NAME fuzz_module COMMAND ${LUA54} -e "package.cpath = '$<TARGET_FILE_DIR:camdyn_module>/?.so;' .. package.cpath"
           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz.lua --seed 2 --seconds 3 --log ${CMAKE_CURRENT_BINARY_DIR}/fuzz-2.log --quiet
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(fuzz_module_env "CAMDYN_FUZZ_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  if(CAMDYN_SANITIZE)
    list(APPEND fuzz_module_env "LD_PRELOAD=${ASAN_LIB}:${UBSAN_LIB}")
  endif()
  set_tests_properties(fuzz_module PROPERTIES ENVIRONMENT "${fuzz_module_env}" TIMEOUT 120)
endif()
