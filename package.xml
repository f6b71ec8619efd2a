<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>giwc_planner</name>
  <version>0.1.0</version>
  <description>
    Dynamically stable CoM trajectory planning for humanoids over multi-contact sequences,
    using the Gravito-Inertial Wrench Cone (GIWC), CasADi and IPOPT.
  </description>
  <maintainer email="maintainers@giwc-planner.invalid">The giwc_planner Authors</maintainer>
  <license>Apache-2.0</license>

  <!-- ROS packages imported by giwc_planner (only its ros/ layer imports them) -->
  <depend>rclpy</depend>
  <depend>builtin_interfaces</depend>
  <depend>diagnostic_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rcl_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>

  <exec_depend>ament_index_python</exec_depend>
  <!-- launch/planner.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>casadi-pip</exec_depend>
  <!--
    No rosdep key exists (rosdistro rosdep/python.yaml) for these runtime dependencies:
    pycddlib (needs libcdd-dev and libgmp-dev), python-flint, mcap and mcap-ros2-support.
    They are pip-installed with the versions of requirements.txt, by scripts/setup_env.sh
    or by the README's recipe for a machine with ROS 2 from apt.
  -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-psutil</test_depend>
  <test_depend>python3-colcon-common-extensions</test_depend>
  <!-- the ros2 command line of test/ros/test_ros2_cli.py -->
  <test_depend>ros2cli</test_depend>
  <test_depend>ros2launch</test_depend>
  <test_depend>ros2node</test_depend>
  <test_depend>ros2param</test_depend>
  <test_depend>ros2run</test_depend>
  <test_depend>ros2service</test_depend>
  <test_depend>ros2topic</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <!--
    No rosdep key exists for the test-only rosbags (a bag reader independent of the
    node's writer): pip-installed from requirements-test.txt.
  -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
