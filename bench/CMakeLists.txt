# Google Benchmark executables; timing goals and measured figures are in
# docs/performance.md.
function(ratvision_add_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark benchmark::benchmark_main)
  ratvision_set_warnings(${name})
endfunction()

ratvision_add_bench(bench_store ratvision::matching)
ratvision_add_bench(bench_synth ratvision::datasets)
# Descriptor benchmarks, each present once its descriptor lands.
foreach(name bench_orb bench_descriptors)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
    ratvision_add_bench(${name} ratvision::eval)
  endif()
endforeach()
