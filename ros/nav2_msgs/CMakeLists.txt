# A one-interface nav2_msgs: Nav2 Jazzy's ComputePathToPose action, unchanged (SOURCE.md),
# built with the rosidl wheels from PyPI by tools/build_ros_interfaces.sh (`make ros`).
# The package keeps Nav2's name so the type name, and with it the type hash, is Nav2's.
cmake_minimum_required(VERSION 3.21)
project(nav2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "action/ComputePathToPose.action"
  DEPENDENCIES builtin_interfaces geometry_msgs nav_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

# The wheels' CMake exports name the Python include folders of the machine they were built
# on (/opt/python/...). Point every imported target at this Python's folders instead, so no
# symlink outside the project is needed. Include folders are read when the build files are
# generated, after this file has run.
if(IGPRM_WHEEL_PYTHON_PREFIX)
  get_property(_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(_dirs AND "${_dirs}" MATCHES "${IGPRM_WHEEL_PYTHON_PREFIX}")
      string(REPLACE "${IGPRM_WHEEL_PYTHON_PREFIX}/include/python3.11" "${IGPRM_PYTHON_INCLUDE}" _dirs "${_dirs}")
      string(REPLACE "${IGPRM_WHEEL_PYTHON_PREFIX}/lib/python3.11/site-packages/numpy/_core/include"
             "${IGPRM_NUMPY_INCLUDE}" _dirs "${_dirs}")
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_dirs}")
    endif()
  endforeach()
endif()
