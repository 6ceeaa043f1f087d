# test_rng.cpp is part of sbnav_core_tests (tests/CMakeLists.txt).
