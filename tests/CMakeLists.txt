# C kernel tests: one runner with a name filter.
add_executable(test_kernel c/test_kernel.c)
target_link_libraries(test_kernel PRIVATE cdkernel)
target_include_directories(test_kernel PRIVATE c)
add_test(NAME kernel COMMAND test_kernel)

# Lua test scripts, run by the built program.
file(GLOB LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_*.lua)
foreach(t ${LUA_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME lua_${name} COMMAND camdyn ${t} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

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
endif()
if(CAMDYN_READLINE)
  add_test(NAME repl_pty COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl.py $<TARGET_FILE:camdyn>)
  add_test(NAME repl_safety COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_safety.py $<TARGET_FILE:camdyn>)
  # a short, seeded run of the REPL input fuzzer (make fuzz runs it long, with fresh seeds)
  add_test(NAME repl_fuzz COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/repl/test_repl_fuzz.py $<TARGET_FILE:camdyn>
           --seconds 8 --seed 1)
endif()
