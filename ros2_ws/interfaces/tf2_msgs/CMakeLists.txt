# tf2_msgs/msg/TFMessage only, for the pip-installed Jazzy environment: no tf2_msgs wheel
# exists on PyPI (docs/tf2_msgs.md).  Built by scripts/build_tf2_msgs.sh into the .venv.
cmake_minimum_required(VERSION 3.21)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)

# The message wheels' exported *__rosidl_generator_py targets name the Python headers of the
# machine that built the wheels (/opt/python/cp311-cp311/include/python3.11), which CMake
# refuses as a non-existent include path: point them at this interpreter's headers instead.
get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _imported)
  if(_target MATCHES "__rosidl_generator_py$")
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(_dirs)
      set(_kept "")
      foreach(_dir IN LISTS _dirs)
        if(EXISTS "${_dir}")
          list(APPEND _kept "${_dir}")
        endif()
      endforeach()
      list(APPEND _kept ${Python3_INCLUDE_DIRS})
      list(REMOVE_DUPLICATES _kept)
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
