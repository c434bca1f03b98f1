find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file; ctest sees each TEST through gtest_discover_tests.
function(hertzcont_test name source)
  cmake_parse_arguments(ARG "" "" "LABELS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE hertzcont::hertzcont GTest::gtest GTest::gmock
                        GTest::gtest_main hertzcont_warnings)
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

hertzcont_test(check_test core/check_test.cc)
hertzcont_test(hertz_contact_test model/hertz_contact_test.cc)
hertzcont_test(physical_rig_test model/physical_rig_test.cc)
hertzcont_test(exact_backbone_test analytic/exact_backbone_test.cc)
hertzcont_test(multiple_scales_test analytic/multiple_scales_test.cc)
hertzcont_test(harmonic_analyzer_test fourier/harmonic_analyzer_test.cc)
hertzcont_test(time_integrator_test ode/time_integrator_test.cc)
hertzcont_test(steady_state_test ode/steady_state_test.cc)
hertzcont_test(continue_test continuation/continue_test.cc)
hertzcont_test(reference_values_test integration/reference_values_test.cc LABELS integration)
target_compile_definitions(reference_values_test PRIVATE
  HERTZCONT_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/data/reference")
target_link_libraries(reference_values_test PRIVATE nlohmann_json::nlohmann_json)

hertzcont_test(cli_test apps/cli_test.cc LABELS integration)
target_compile_definitions(cli_test PRIVATE HERTZCONT_CLI="$<TARGET_FILE:hertzcont_cli>")
add_dependencies(cli_test hertzcont_cli)
target_link_libraries(cli_test PRIVATE nlohmann_json::nlohmann_json)
