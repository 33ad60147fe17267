ca_add_test(NAME anchoring_camera_test SOURCES camera_test.cpp LIBS anchoring::anchoring)
