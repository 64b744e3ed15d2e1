# Turns each OpenCL C file into a raw string in one generated C++ file:
#   namespace sightline::opencl::sources { extern const char* const <stem>; }
# Usage: cmake -DOUTPUT=<file.cpp> -DSOURCES=<a.cl|b.cl> -P embed_opencl.cmake
set(body "// Generated from kernels/opencl/*.cl by cmake/embed_opencl.cmake. Do not edit.\n")
string(APPEND body "#include \"kernels/opencl/sources.hpp\"\n\nnamespace sightline::opencl::sources {\n")
string(REPLACE "|" ";" SOURCES "${SOURCES}")
foreach(src IN LISTS SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  file(READ ${src} text)
  string(FIND "${text}" ")sightline_cl\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${src} contains the raw-string delimiter")
  endif()
  string(APPEND body "extern const char* const ${stem} = R\"sightline_cl(${text})sightline_cl\";\n")
endforeach()
string(APPEND body "}  // namespace sightline::opencl::sources\n")
file(WRITE ${OUTPUT}.tmp "${body}")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)
