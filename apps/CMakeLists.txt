file(READ ${PROJECT_SOURCE_DIR}/data/materials.json MATERIALS_JSON)
configure_file(hertzcont/embedded_data.cc.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_data.cc @ONLY)

add_executable(hertzcont_cli
  hertzcont/main.cc
  hertzcont/common.cc
  hertzcont/physical_command.cc
  hertzcont/backbone_command.cc
  hertzcont/simulate_command.cc
  hertzcont/frf_command.cc
  hertzcont/sweep_command.cc
  hertzcont/contact_loss_command.cc
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_data.cc)
set_target_properties(hertzcont_cli PROPERTIES OUTPUT_NAME hertzcont)
target_include_directories(hertzcont_cli PRIVATE hertzcont)
target_link_libraries(hertzcont_cli PRIVATE hertzcont::hertzcont CLI11::CLI11
                      nlohmann_json::nlohmann_json hertzcont_warnings)
install(TARGETS hertzcont_cli RUNTIME DESTINATION bin)
