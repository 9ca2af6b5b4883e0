pggpm_add_test(test_io_binary test_binary.cpp)
