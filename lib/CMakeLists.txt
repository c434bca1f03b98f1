add_library(hertzcont
  hertzcont/core/check.cc
  hertzcont/core/small_lu.cc
  hertzcont/core/bordered_lu.cc
  hertzcont/core/quadrature.cc
  hertzcont/model/oscillator.cc
  hertzcont/model/hertz_contact.cc
  hertzcont/model/duffing_oscillator.cc
  hertzcont/model/van_der_pol_oscillator.cc
  hertzcont/model/physical_rig.cc
  hertzcont/analytic/exact_backbone.cc
  hertzcont/analytic/multiple_scales.cc
  hertzcont/fourier/harmonic_analyzer.cc
  hertzcont/ode/time_integrator.cc
  hertzcont/ode/steady_state.cc
  hertzcont/ode/free_vibration.cc
  hertzcont/ode/monodromy.cc
  hertzcont/ode/taylor_flow.cc
  hertzcont/ode/variational.cc
  hertzcont/continuation/continue.cc
  hertzcont/continuation/corrector.cc
  hertzcont/continuation/events.cc
  hertzcont/fourier/real_fft.cc
  hertzcont/periodic/harmonic_balance.cc
  hertzcont/periodic/frequency_response.cc
  hertzcont/periodic/traced_response.cc
  hertzcont/periodic/jumps.cc
  hertzcont/periodic/shooting.cc
  hertzcont/periodic/multiple_shooting.cc
  hertzcont/periodic/two_parameter.cc
  hertzcont/periodic/contact_loss.cc
  hertzcont/periodic/backbone.cc
  hertzcont/io/frequency_response_io.cc
  hertzcont/io/gnuplot.cc
  hertzcont/io/contact_loss_io.cc
  hertzcont/sweep/stepped_sine_sweep.cc
)
add_library(hertzcont::hertzcont ALIAS hertzcont)

# FFTW's planner searches for 0.3-1.7 ms per new size even with FFTW_ESTIMATE, and a `jumps`
# process plans three: the library carries the planner's choices as wisdom, made here by the
# FFTW it links, through its own planning code (fourier/fft_wisdom_tool.cc).
add_executable(hertzcont_fft_wisdom hertzcont/fourier/fft_wisdom_tool.cc hertzcont/fourier/real_fft.cc
  hertzcont/core/check.cc)
target_include_directories(hertzcont_fft_wisdom PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hertzcont_fft_wisdom PRIVATE PkgConfig::FFTW3 Threads::Threads hertzcont_warnings)
target_compile_features(hertzcont_fft_wisdom PRIVATE cxx_std_20)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fft_wisdom.cc
  COMMAND hertzcont_fft_wisdom ${CMAKE_CURRENT_BINARY_DIR}/fft_wisdom.cc
  DEPENDS hertzcont_fft_wisdom
  COMMENT "Recording FFTW's plans for the library's sample counts")
target_sources(hertzcont PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/fft_wisdom.cc)
# The Hertz force's sample kernel takes square roots of clamped, non-negative compressions:
# without errno to maintain, nor floating-point exception flags (nothing reads them), the
# compiler vectorises them (hertz_contact.cc).
set_source_files_properties(hertzcont/model/hertz_contact.cc PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math")
target_include_directories(hertzcont PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(hertzcont
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
          PkgConfig::FFTW3 $<BUILD_INTERFACE:hertzcont_warnings>)
target_compile_features(hertzcont PUBLIC cxx_std_20)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS hertzcont EXPORT hertzcontTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# detail/: headers internal to a module (ode, continuation), not part of the API.
install(DIRECTORY hertzcont DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
  PATTERN "detail" EXCLUDE)
install(EXPORT hertzcontTargets NAMESPACE hertzcont:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hertzcont)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hertzcontConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hertzcontConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hertzcont)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hertzcontConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hertzcontConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/hertzcontConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hertzcont)
