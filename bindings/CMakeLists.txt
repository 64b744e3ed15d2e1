add_subdirectory(cli)
if(SIGHTLINE_PYTHON)
  add_subdirectory(python)
endif()
