ca_add_test(NAME features_geometry_test SOURCES geometry_test.cpp LIBS features::features)
