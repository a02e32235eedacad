ratvision_add_test(eval_metrics_test SOURCES metrics_test.cpp DEPS ratvision::eval)
ratvision_add_test(eval_result_files_test SOURCES result_files_test.cpp DEPS ratvision::eval)
ratvision_add_test(eval_plots_test SOURCES plots_test.cpp DEPS ratvision::eval opencv_imgcodecs opencv_imgproc)
ratvision_add_test(eval_benchmark_test SOURCES benchmark_test.cpp DEPS ratvision::eval nlohmann_json::nlohmann_json)
