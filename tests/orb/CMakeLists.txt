ratvision_add_test(orb_test SOURCES feature_matching_test.cpp feature_store_test.cpp flann_lsh_test.cpp orb_test.cpp
  DEPS ratvision::matching ratvision::datasets opencv_core)

# ORB retrieval end to end: the benchmark driver and the `ratvision` binary.
ratvision_add_test(orb_retrieval_test SOURCES orb_retrieval_test.cpp
  DEPS ratvision::eval ratvision::datasets nlohmann_json::nlohmann_json)
target_compile_definitions(orb_retrieval_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(orb_retrieval_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(orb_retrieval_test ratvision)
