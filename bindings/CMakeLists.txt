if(SIGHTLINE_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(cli)
