# The scalar reference of every kernel: the specification the accelerated backends are held to.
# It includes nothing but its own headers and the standard library (kernel_types.hpp: the plain types).
add_library(sightline_fallback OBJECT harris.cpp correlation.cpp selection.cpp peak.cpp)
target_include_directories(sightline_fallback PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_options(sightline_fallback PRIVATE ${SIGHTLINE_EXACT_FLAGS})

if(NOT SIGHTLINE_KERNELS_ONLY)
  # The core's public sightline/types.hpp re-exports these types and includes this header by a path
  # relative to itself (fallback/kernel_types.hpp): install it beside it.
  install(FILES kernel_types.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sightline/fallback)
endif()
