cmake_minimum_required(VERSION 3.16)
project(tactile_grasp_controller LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)
# kdl_parser's CMake config drags in urdf, pluginlib and ament; the library and its header are
# all the core needs.
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
# COIN-OR CLP: the tests' oracle of the real-time force-closure solver (required with testing)
# and the benchmark's "before" figure; the library does not use it.
if(CATKIN_ENABLE_TESTING)
  pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
else()
  pkg_check_modules(CLP QUIET IMPORTED_TARGET clp)
endif()

# The ros_control stack is optional: Debian does not package it. Without it, everything but
# the plugin builds and the test summary says that the plugin tests were skipped.
set(TGC_ROS_CONTROL_PACKAGES controller_interface hardware_interface joint_trajectory_controller
    realtime_tools control_msgs)
set(TGC_HAVE_ROS_CONTROL TRUE)
foreach(pkg ${TGC_ROS_CONTROL_PACKAGES})
  find_package(${pkg} QUIET)
  if(NOT ${pkg}_FOUND)
    set(TGC_HAVE_ROS_CONTROL FALSE)
    list(APPEND TGC_MISSING_ROS_CONTROL ${pkg})
  endif()
endforeach()
if(TGC_HAVE_ROS_CONTROL)
  message(STATUS "ros_control found: the TactileGraspController plugin will be built")
  file(WRITE ${CMAKE_BINARY_DIR}/ros_control_status.txt "found\n")
else()
  string(REPLACE ";" ", " _missing "${TGC_MISSING_ROS_CONTROL}")
  message(STATUS "ros_control not found (${_missing}): skipping the plugin and its tests")
  file(WRITE ${CMAKE_BINARY_DIR}/ros_control_status.txt "missing: ${_missing}\n")
endif()

# ---- Python packages for catkin (setup.py): relays in devel, `setup.py install` in install ----
# Before generate_messages() and the dynamic_reconfigure options, as catkin requires, so that the
# generated msg/srv/cfg modules join the package tactile_grasp_controller.
catkin_python_setup()

# ---- The project's venv in the devel space (tools/setup.sh sets TGC_PYTHON_VENV) ------------
# Every catkin test runs through build/catkin_generated/env_cached.sh, a replay of the devel
# environment taken at configure time, and catkin's relays of Python nodes run
# PYTHON_EXECUTABLE (/usr/bin/python3) whatever PATH says. This hook, replayed with it, puts the
# venv's bin first on PATH and its site-packages on PYTHONPATH, so rostest's nodes see the venv
# (LabJackPython, numpy, rosbags) whatever environment `make test` was started from.
set(TGC_PYTHON_VENV "" CACHE PATH "venv the devel space's processes see (tools/setup.sh sets it)")
if(TGC_PYTHON_VENV)
  catkin_add_env_hooks(50.tactile_grasp_venv SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tools
                       SKIP_INSTALL)
endif()

# dynamic_reconfigure of the plugin's tunables (generated only where the plugin is built).
if(TGC_HAVE_ROS_CONTROL)
  find_package(catkin REQUIRED COMPONENTS message_generation std_msgs dynamic_reconfigure)
  generate_dynamic_reconfigure_options(cfg/TactileGrasp.cfg)
endif()

# The messages of the robot, the driver and the simulation, defined once (the Python bag writer
# reads the same files), and the controller's services.
add_message_files(DIRECTORY msg FILES GraspState.msg SimulatedObject.msg TactileForces.msg)
add_service_files(DIRECTORY srv FILES SetGains.srv SetMode.srv SetNoiseThreshold.srv
                  SetStiffness.srv SetTargetForce.srv InjectSensorFault.srv PlaceObject.srv
                  PushObject.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS tactile_grasp_controller/include
  LIBRARIES tactile_grasp_core
  CATKIN_DEPENDS message_runtime std_msgs
)

# ---- Core: middleware-agnostic, no ROS headers -------------------------------------------
add_library(tactile_grasp_core
  tactile_grasp_controller/src/core/contact_detector.cpp
  tactile_grasp_controller/src/core/cusum.cpp
  tactile_grasp_controller/src/core/stiffness_estimator.cpp
  tactile_grasp_controller/src/core/object_frame.cpp
  tactile_grasp_controller/src/core/force_closure.cpp
  tactile_grasp_controller/src/core/grasp_controller.cpp
  tactile_grasp_controller/src/core/grasp_force_law.cpp
  tactile_grasp_controller/src/core/max_min_program.cpp
  tactile_grasp_controller/src/core/finger_servo.cpp
  tactile_grasp_controller/src/core/gripper_plant.cpp
  tactile_grasp_controller/src/core/load_cells.cpp
  tactile_grasp_controller/src/core/parameters.cpp
  tactile_grasp_controller/src/core/phase.cpp
  tactile_grasp_controller/src/core/sensor_kinematics.cpp
)
target_include_directories(tactile_grasp_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/tactile_grasp_controller/include
  ${orocos_kdl_INCLUDE_DIRS} ${KDL_PARSER_INCLUDE_DIR})
target_link_libraries(tactile_grasp_core PUBLIC
  Eigen3::Eigen ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY} PkgConfig::URDFDOM
  yaml-cpp pthread)
set_target_properties(tactile_grasp_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

find_package(benchmark QUIET)

# ---- The ros_control plugin (only with ros_control) --------------------------------------
if(TGC_HAVE_ROS_CONTROL)
  find_package(catkin REQUIRED COMPONENTS roscpp pluginlib actionlib dynamic_reconfigure controller_interface
               hardware_interface joint_trajectory_controller realtime_tools control_msgs
               trajectory_msgs controller_manager)
  add_library(tactile_grasp_controller_plugin
    tactile_grasp_controller/src/ros/grasp_state_publishing.cpp
    tactile_grasp_controller/src/ros/parameter_loading.cpp
    tactile_grasp_controller/src/ros/runtime_configuration.cpp
    tactile_grasp_controller/src/ros/tactile_grasp_controller.cpp
    tactile_grasp_controller/src/ros/tactile_input.cpp
    tactile_grasp_controller/src/ros/trajectory_commands.cpp
    tactile_grasp_controller/src/ros/trajectory_validation.cpp)
  target_include_directories(tactile_grasp_controller_plugin PUBLIC ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/include)
  # JTC 0.21's header defines non-inline functions (joint_trajectory_controller::internal), so
  # it may be compiled once per library: the plugin's files, one concern each, are compiled as
  # one translation unit.
  set_target_properties(tactile_grasp_controller_plugin PROPERTIES UNITY_BUILD ON
    UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(tactile_grasp_controller_plugin tactile_grasp_core ${catkin_LIBRARIES})
  add_dependencies(tactile_grasp_controller_plugin ${PROJECT_NAME}_generate_messages_cpp
                   ${PROJECT_NAME}_gencfg)
  set_target_properties(tactile_grasp_controller_plugin PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib)

  # The fake gripper's RobotHW: the node's robot, and the in-process tests' and benchmark's.
  add_library(tactile_grasp_fake_hw STATIC tactile_grasp_controller/src/ros/fake_gripper_hw.cpp)
  target_include_directories(tactile_grasp_fake_hw PUBLIC ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/include)
  target_link_libraries(tactile_grasp_fake_hw tactile_grasp_core ${catkin_LIBRARIES})

  add_executable(fake_gripper_node tactile_grasp_controller/src/ros/fake_gripper_node.cpp)
  target_link_libraries(fake_gripper_node tactile_grasp_fake_hw)
  add_dependencies(fake_gripper_node ${PROJECT_NAME}_generate_messages_cpp)

  if(benchmark_FOUND)
    add_executable(plugin_benchmark benchmark/plugin_benchmark.cpp)
    target_include_directories(plugin_benchmark PRIVATE test/ros)
    target_link_libraries(plugin_benchmark tactile_grasp_controller_plugin tactile_grasp_fake_hw
                          benchmark::benchmark)
  endif()

  if(CATKIN_ENABLE_TESTING)
    find_package(rostest REQUIRED)
    add_rostest(test/ros/fake_gripper.test
      DEPENDENCIES tactile_grasp_controller_plugin fake_gripper_node)
    # Every launch file parses and names nodes that exist (the TIAGo one cannot run here).
    find_package(roslaunch REQUIRED)
    roslaunch_add_file_check(launch DEPENDENCIES fake_gripper_node)
    add_rostest(test/ros/controller_swap.test
      DEPENDENCIES tactile_grasp_controller_plugin fake_gripper_node)
    add_rostest(test/ros/fake_gripper_hardware_tactile.test
      DEPENDENCIES tactile_grasp_controller_plugin fake_gripper_node)
    add_rostest(test/ros/fake_gripper_settle_timeout.test
      DEPENDENCIES tactile_grasp_controller_plugin fake_gripper_node)
    add_rostest_gtest(test_jtc_equivalence test/ros/jtc_equivalence.test
      test/ros/test_jtc_equivalence.cpp)
    target_include_directories(test_jtc_equivalence PRIVATE test/ros)
    target_link_libraries(test_jtc_equivalence tactile_grasp_controller_plugin
                          tactile_grasp_fake_hw)
    add_rostest_gtest(test_jtc_compatibility test/ros/jtc_compatibility.test
      test/ros/test_jtc_compatibility.cpp test/core/allocation_counter.cpp)
    target_include_directories(test_jtc_compatibility PRIVATE test/ros test/core)
    target_link_libraries(test_jtc_compatibility tactile_grasp_controller_plugin
                          tactile_grasp_fake_hw)
    add_rostest_gtest(test_tactile_input test/ros/tactile_input.test
      test/ros/test_tactile_input.cpp)
    target_include_directories(test_tactile_input PRIVATE test/ros)
    target_link_libraries(test_tactile_input tactile_grasp_controller_plugin tactile_grasp_fake_hw)
    add_rostest_gtest(test_release test/ros/release.test test/ros/test_release.cpp)
    target_include_directories(test_release PRIVATE test/ros)
    target_link_libraries(test_release tactile_grasp_controller_plugin tactile_grasp_fake_hw)
    add_rostest_gtest(test_hardware_tactile test/ros/hardware_tactile.test
      test/ros/test_hardware_tactile.cpp test/core/allocation_counter.cpp)
    target_include_directories(test_hardware_tactile PRIVATE test/ros test/core)
    target_link_libraries(test_hardware_tactile tactile_grasp_controller_plugin
                          tactile_grasp_fake_hw)
  endif()
endif()

# ---- Python bindings: tactile_grasp_controller._core, next to the package's Python sources --
# Debian's interpreter, with its headers; pybind11 then uses CMake's FindPython3 whether or not a
# dependency looked for Python3 before.
set(Python3_EXECUTABLE /usr/bin/python3)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core tactile_grasp_controller/src/bindings/core_module.cpp)
target_link_libraries(_core PRIVATE tactile_grasp_core)
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tactile_grasp_controller/python/tactile_grasp_controller)

# ---- tactile_grasp_controller._bag_columns: the analysis's compiled bag reader (optional) ----
# ROS 1 bags streamed chunk by chunk into numpy columns with Debian's rosbag_storage
# (ChunkedFile, bz2/lz4), cpp_common's ros::Header and roscpp_serialization. Without them only
# this module is skipped: the analysis reads bags with rosbags instead.
find_package(rosbag_storage QUIET)
find_package(cpp_common QUIET)
find_package(roscpp_serialization QUIET)
# liblz4 (a dependency of rosbag's roslz4) for LZ4 frames roslz4 refuses (rosbags writes them).
pkg_check_modules(TGC_LZ4 QUIET IMPORTED_TARGET liblz4)
if(rosbag_storage_FOUND AND cpp_common_FOUND AND roscpp_serialization_FOUND AND TGC_LZ4_FOUND
   AND pybind11_FOUND)
  set(TGC_HAVE_BAG_COLUMNS TRUE)
  message(STATUS "rosbag_storage found: building tactile_grasp_controller._bag_columns")
  add_library(tactile_grasp_bag STATIC
    tactile_grasp_controller/src/bag/bag_stream.cpp
    tactile_grasp_controller/src/bag/column_decoders.cpp
    tactile_grasp_controller/src/bag/column_reader.cpp)
  target_include_directories(tactile_grasp_bag PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/tactile_grasp_controller/include)
  target_include_directories(tactile_grasp_bag SYSTEM PUBLIC ${rosbag_storage_INCLUDE_DIRS}
    ${cpp_common_INCLUDE_DIRS} ${roscpp_serialization_INCLUDE_DIRS})
  target_link_libraries(tactile_grasp_bag PUBLIC ${rosbag_storage_LIBRARIES} ${cpp_common_LIBRARIES}
    ${roscpp_serialization_LIBRARIES} PkgConfig::TGC_LZ4)
  set_target_properties(tactile_grasp_bag PROPERTIES POSITION_INDEPENDENT_CODE ON)
  pybind11_add_module(_bag_columns tactile_grasp_controller/src/bindings/bag_columns_module.cpp)
  target_link_libraries(_bag_columns PRIVATE tactile_grasp_bag)
  set_target_properties(_bag_columns PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tactile_grasp_controller/python/tactile_grasp_controller)
else()
  set(TGC_HAVE_BAG_COLUMNS FALSE)
  message(STATUS "rosbag_storage not found (librosbag-storage-dev, with liblz4 and pybind11): "
                 "skipping tactile_grasp_controller._bag_columns; the analysis falls back to "
                 "rosbags")
endif()

# ---- Benchmarks ---------------------------------------------------------------------------
if(benchmark_FOUND AND CLP_FOUND)
  add_executable(core_benchmark benchmark/core_benchmark.cpp test/core/test_support.cpp
    test/core/spring_plant.cpp test/core/clp_force_closure.cpp)
  target_include_directories(core_benchmark PRIVATE test/core)
  target_link_libraries(core_benchmark tactile_grasp_core PkgConfig::CLP benchmark::benchmark)
  target_compile_definitions(core_benchmark PRIVATE TGC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

# ---- Tests --------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  set(TGC_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}")
  foreach(name contact_detector parameters sensor_kinematics force_closure max_min_program
               grasp_force_law grasp_controller allocation gripper_plant load_cell_faults latest_value
               cusum stiffness_estimator object_frame)
    catkin_add_gtest(test_${name} test/core/test_${name}.cpp test/core/test_support.cpp
                     test/core/spring_plant.cpp)
    target_link_libraries(test_${name} tactile_grasp_core gtest_main)
    target_compile_definitions(test_${name} PRIVATE TGC_SOURCE_DIR="${TGC_TEST_DATA}")
  endforeach()
  target_sources(test_allocation PRIVATE test/core/allocation_counter.cpp)
  foreach(name force_closure max_min_program)
    target_sources(test_${name} PRIVATE test/core/clp_force_closure.cpp)
    target_link_libraries(test_${name} PkgConfig::CLP)
  endforeach()

  # The LabJack publisher needs rospy and Debian's ROS packages only, not ros_control.
  find_package(rostest REQUIRED)
  add_rostest(test/ros/labjack_publisher.test)
  # Stream mode on LabJackPython's real u6.U6 over the Exodriver stand-in of test/python: from
  # the source tree only.
  add_rostest(test/ros/labjack_stream.test)
endif()

# ---- Install (catkin_make_isolated --install, catkin build with an install space) -----------
# The Python packages are installed by catkin_python_setup() above, msg/srv/cfg by their
# generators, package.xml by catkin_package().
install(TARGETS tactile_grasp_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
# bag/: the headers of the static library inside _bag_columns, not an installed library.
install(DIRECTORY tactile_grasp_controller/include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION}
  PATTERN bag EXCLUDE)
# The bindings, beside the installed Python package; they find the core library two levels up
# (lib/python3/dist-packages/tactile_grasp_controller -> lib).
set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../../..")
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
if(TGC_HAVE_BAG_COLUMNS)
  install(TARGETS _bag_columns LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
endif()
install(DIRECTORY config launch urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY tactile_labjack_driver/udev DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
  USE_SOURCE_PERMISSIONS)
catkin_install_python(PROGRAMS tactile_labjack_driver/nodes/labjack_publisher.py
  tactile_grasp_controller/nodes/swap_controller.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(TGC_HAVE_ROS_CONTROL)
  install(TARGETS tactile_grasp_controller_plugin
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  install(TARGETS fake_gripper_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(FILES tactile_grasp_controller_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()
# The rostests whose test nodes are Python scripts, so that `rostest tactile_grasp_controller
# fake_gripper.test` runs from an install space; those with gtest nodes run from the build only.
if(CATKIN_ENABLE_TESTING)
  set(_tgc_test_share ${CATKIN_PACKAGE_SHARE_DESTINATION}/test/ros)
  install(FILES test/ros/fake_gripper.test test/ros/fake_gripper_hardware_tactile.test
    test/ros/fake_gripper_settle_timeout.test
    test/ros/controller_swap.test test/ros/labjack_publisher.test test/ros/labjack_calibration.yaml
    test/ros/ros_test_support.py DESTINATION ${_tgc_test_share})
  install(PROGRAMS test/ros/test_grasp_actions.py test/ros/test_controller_swap.py
    test/ros/test_labjack_publisher.py DESTINATION ${_tgc_test_share})
endif()
