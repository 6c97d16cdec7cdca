# C kernel tests: one runner, each test also registered by name.
add_executable(test_kernel c/test_kernel.c)
target_link_libraries(test_kernel PRIVATE cdkernel)
target_include_directories(test_kernel PRIVATE c)
add_test(NAME kernel COMMAND test_kernel)
