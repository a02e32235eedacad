# Script mode: writes OUTPUT, a C++ file holding every CONFIG_DIR/*.json as
# a string in namespace NAMESPACE (default ratvision::descriptors), so the
# presets ship inside the binary.
if(NOT NAMESPACE)
  set(NAMESPACE ratvision::descriptors)
endif()
file(GLOB files "${CONFIG_DIR}/*.json")
list(SORT files)
set(names "")
set(texts "")
list(LENGTH files count)
foreach(f ${files})
  get_filename_component(name ${f} NAME_WE)
  file(READ ${f} text)
  string(APPEND names "    \"${name}\",\n")
  string(APPEND texts "    R\"ratvision_json(${text})ratvision_json\",\n")
endforeach()
file(WRITE ${OUTPUT}.tmp "// Generated from ${CONFIG_DIR}/*.json; do not edit.\n#include <cstddef>\nnamespace ${NAMESPACE} {\nextern const char* const kPresetNames[];\nextern const char* const kPresetTexts[];\nextern const size_t kNumPresets;\nconst char* const kPresetNames[] = {\n${names}    nullptr};\nconst char* const kPresetTexts[] = {\n${texts}    nullptr};\nconst size_t kNumPresets = ${count};\n}  // namespace ${NAMESPACE}\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUTPUT}.tmp ${OUTPUT})
