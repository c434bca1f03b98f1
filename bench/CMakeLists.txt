find_package(benchmark REQUIRED)

add_executable(bench_frf bench_frf.cc)
target_link_libraries(bench_frf PRIVATE hertzcont::hertzcont benchmark::benchmark PkgConfig::FFTW3
                      hertzcont_warnings)  # FFTW: wisdom forgotten and imported
target_compile_definitions(bench_frf PRIVATE HERTZCONT_CLI="$<TARGET_FILE:hertzcont_cli>"
                           HERTZCONT_FFTW_START="$<TARGET_FILE:bench_fftw_start>")
add_dependencies(bench_frf hertzcont_cli bench_fftw_start)

# The floor under BM_JumpsProcess: a process that only starts FFTW as a `jumps` run does,
# linked as the CLI is (statically where it is).
add_executable(bench_fftw_start fftw_start.cc)
if(HERTZCONT_CLI_STATIC)
  add_dependencies(bench_fftw_start hertzcont)
  target_include_directories(bench_fftw_start PRIVATE
    $<TARGET_PROPERTY:hertzcont,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(bench_fftw_start PRIVATE $<TARGET_FILE:hertzcont> ${HERTZCONT_CLI_ARCHIVES}
                        Eigen3::Eigen Threads::Threads hertzcont_warnings)
  target_compile_features(bench_fftw_start PRIVATE cxx_std_20)
  target_link_options(bench_fftw_start PRIVATE -static)
else()
  target_link_libraries(bench_fftw_start PRIVATE hertzcont::hertzcont hertzcont_warnings)
endif()

add_executable(bench_shooting bench_shooting.cc)
target_link_libraries(bench_shooting PRIVATE hertzcont::hertzcont benchmark::benchmark hertzcont_warnings)

add_executable(bench_contact_loss bench_contact_loss.cc)
target_link_libraries(bench_contact_loss PRIVATE hertzcont::hertzcont benchmark::benchmark hertzcont_warnings)
