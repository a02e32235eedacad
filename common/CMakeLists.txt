ratvision_add_module(common
  SOURCES file_io.cpp output_folder.cpp fault_injection.cpp allocator.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json)
