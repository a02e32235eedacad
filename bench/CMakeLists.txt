# Google Benchmark executables; timing goals and measured figures are in
# docs/performance.md.
function(ratvision_add_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark benchmark::benchmark_main)
  ratvision_set_warnings(${name})
endfunction()

ratvision_add_bench(bench_store ratvision::matching ratvision::datasets)
ratvision_add_bench(bench_synth ratvision::datasets)
ratvision_add_bench(bench_descriptors ratvision::descriptors ratvision::datasets)
ratvision_add_bench(bench_ft ratvision::descriptors)
ratvision_add_bench(bench_gabor ratvision::descriptors)
ratvision_add_bench(bench_orb ratvision::eval)
ratvision_add_bench(bench_cuf ratvision::slam)

# A plain executable, not Google Benchmark: odometry drift on the synthetic
# world as a markdown table (docs/odometry.md).
add_executable(odometry_drift odometry_drift.cpp)
target_link_libraries(odometry_drift PRIVATE ratvision::odometry ratvision::eval ratvision::datasets)
ratvision_set_warnings(odometry_drift)
ratvision_add_bench(bench_posecells ratvision::slam)
ratvision_add_bench(bench_experience_map ratvision::slam)
ratvision_add_bench(bench_sequence ratvision::matching)
