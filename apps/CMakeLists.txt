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
set(HERTZCONT_CLI_STATIC OFF)
if(HERTZCONT_STATIC_CLI AND NOT HERTZCONT_SANITIZE)
  # By file: Debian's SUNDIALS::*_static targets name the shared sunmatrixdense in their
  # interface.
  set(HERTZCONT_CLI_ARCHIVES)
  set(HERTZCONT_CLI_STATIC ON)
  foreach(name sundials_cvodes sundials_nvecserial sundials_sunlinsoldense sundials_sunmatrixdense
          fftw3 c)
    find_library(HERTZCONT_ARCHIVE_${name} NAMES lib${name}.a)
    if(HERTZCONT_ARCHIVE_${name})
      list(APPEND HERTZCONT_CLI_ARCHIVES ${HERTZCONT_ARCHIVE_${name}})
    else()
      set(HERTZCONT_CLI_STATIC OFF)
    endif()
  endforeach()
  list(REMOVE_ITEM HERTZCONT_CLI_ARCHIVES ${HERTZCONT_ARCHIVE_c})  # -static brings libc
endif()
# bench/ links its FFTW start-up process as this CLI is linked, to measure the same start-up.
set(HERTZCONT_CLI_STATIC ${HERTZCONT_CLI_STATIC} PARENT_SCOPE)
set(HERTZCONT_CLI_ARCHIVES ${HERTZCONT_CLI_ARCHIVES} PARENT_SCOPE)
if(HERTZCONT_CLI_STATIC)
  # The library's own usage requirements name the shared SUNDIALS and FFTW: link its archive
  # and the static dependencies by hand instead.
  add_dependencies(hertzcont_cli hertzcont)
  target_include_directories(hertzcont_cli PRIVATE
    $<TARGET_PROPERTY:hertzcont,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(hertzcont_cli PRIVATE $<TARGET_FILE:hertzcont> ${HERTZCONT_CLI_ARCHIVES}
                        Eigen3::Eigen Threads::Threads CLI11::CLI11 nlohmann_json::nlohmann_json
                        hertzcont_warnings)
  target_compile_features(hertzcont_cli PRIVATE cxx_std_20)
  target_link_options(hertzcont_cli PRIVATE -static)
  message(STATUS "hertzcont CLI: linked statically")
else()
  target_link_libraries(hertzcont_cli PRIVATE hertzcont::hertzcont CLI11::CLI11
                        nlohmann_json::nlohmann_json hertzcont_warnings)
  message(STATUS "hertzcont CLI: linked dynamically")
endif()
install(TARGETS hertzcont_cli RUNTIME DESTINATION bin)
