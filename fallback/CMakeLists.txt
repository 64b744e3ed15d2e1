# The scalar reference of every kernel: the specification the accelerated backends are held to.
add_library(sightline_fallback OBJECT harris.cpp correlation.cpp selection.cpp)
target_include_directories(sightline_fallback PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/core/include>)
target_compile_options(sightline_fallback PRIVATE ${SIGHTLINE_EXACT_FLAGS})
