ratvision_add_module(common
  SOURCES file_io.cpp allocator.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json)
