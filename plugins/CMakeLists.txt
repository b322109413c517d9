# One folder per plugin kind, one sub-folder (and one MODULE library) per plugin. Every plugin
# links the core API only; see stereobench_add_plugin() in cmake/StereobenchPlugin.cmake.
foreach(kind sources detectors stereo trackers estimators fusion)
  file(GLOB plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  list(SORT plugin_dirs)
  foreach(dir ${plugin_dirs})
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
