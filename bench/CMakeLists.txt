find_package(benchmark REQUIRED)

add_executable(bench_frf bench_frf.cc)
target_link_libraries(bench_frf PRIVATE hertzcont::hertzcont benchmark::benchmark PkgConfig::FFTW3
                      hertzcont_warnings)  # FFTW: wisdom forgotten and imported
target_compile_definitions(bench_frf PRIVATE HERTZCONT_CLI="$<TARGET_FILE:hertzcont_cli>")
add_dependencies(bench_frf hertzcont_cli)

add_executable(bench_shooting bench_shooting.cc)
target_link_libraries(bench_shooting PRIVATE hertzcont::hertzcont benchmark::benchmark hertzcont_warnings)

add_executable(bench_contact_loss bench_contact_loss.cc)
target_link_libraries(bench_contact_loss PRIVATE hertzcont::hertzcont benchmark::benchmark hertzcont_warnings)
