# Programs that use the library as a user would, compiled with it and run as tests.
add_executable(jumps_example jumps_example.cc)
target_link_libraries(jumps_example PRIVATE hertzcont::hertzcont hertzcont_warnings)
# The benchmark curve's two jumps, to AUTO-07p's eight digits (data/reference/public_checks.json).
add_test(NAME Example.Jumps COMMAND jumps_example)
set_tests_properties(Example.Jumps PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "jump down at omega = 0\\.95637823.*jump up   at omega = 0\\.98339331.*curve: ")
