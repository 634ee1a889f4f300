"""scripts/check-sources on a small fake workspace: each rule fails on the violation it names and
passes on the allowed forms (pytest, no ROS master)."""
import importlib.machinery
import importlib.util
import os
import textwrap

import pytest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..", "scripts", "check-sources")


def load():
    loader = importlib.machinery.SourceFileLoader("check_sources", SCRIPT)
    spec = importlib.util.spec_from_loader("check_sources", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    mod.rospack_names = lambda: set()  # the fixed ROS_ROOTS list is enough here, and faster
    return mod


cs = load()


def write(root, rel, text):
    path = os.path.join(str(root), rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(textwrap.dedent(text))


def package(root, name, depends=(), test_depends=(), catkin_depends=(), depends_cmake=()):
    deps = "".join("<depend>%s</depend>" % d for d in depends)
    tdeps = "".join("<test_depend>%s</test_depend>" % d for d in test_depends)
    write(root, "src/%s/package.xml" % name,
          '<?xml version="1.0"?><package format="2"><name>%s</name>%s%s</package>' % (name, deps, tdeps))
    write(root, "src/%s/CMakeLists.txt" % name,
          "project(%s)\ncatkin_package(INCLUDE_DIRS include CATKIN_DEPENDS %s DEPENDS %s)\n"
          % (name, " ".join(catkin_depends), " ".join(depends_cmake)))


@pytest.fixture
def ws(tmp_path):
    package(tmp_path, "trolley_b")
    write(tmp_path, "src/trolley_b/include/trolley_b/plain.h", "#include <vector>\n")
    write(tmp_path, "src/trolley_b/include/trolley_b/ros_b.h", "#include <ros/ros.h>\n")
    return tmp_path


def run(root, pkg):
    w = cs.Workspace(str(root))
    return cs.check_ros_free(w, pkg), cs.check_declared(w, pkg), cs.check_exported(w, pkg)


def test_clean_package_passes(ws):
    package(ws, "trolley_a", depends=["trolley_b", "roscpp", "eigen"], catkin_depends=["trolley_b"],
            depends_cmake=["EIGEN3"])
    write(ws, "src/trolley_a/include/trolley_a/core.h", "#include <Eigen/Core>\n#include \"trolley_b/plain.h\"\n")
    write(ws, "src/trolley_a/src/core.cpp", "#include \"trolley_a/core.h\"\n// #include <ros/ros.h>\n#include <cmath>\n")
    write(ws, "src/trolley_a/src/a_nodelet.cpp", "#include <ros/ros.h>\n#include \"trolley_b/ros_b.h\"\n")
    write(ws, "src/trolley_a/src/nodelets/adapter.cpp", "#include <nodelet/nodelet.h>\n")
    assert run(ws, "trolley_a")[0] == []
    assert run(ws, "trolley_a")[2] == []


def test_core_with_ros_header_fails(ws):
    package(ws, "trolley_a", depends=["roscpp", "sensor_msgs"])
    write(ws, "src/trolley_a/src/core.cpp", "#include <cmath>\n#include <sensor_msgs/PointCloud2.h>\n")
    ros_free, _, _ = run(ws, "trolley_a")
    assert len(ros_free) == 1 and "trolley_a/src/core.cpp:2" in ros_free[0] and "sensor_msgs" in ros_free[0]


def test_core_through_a_front_end_header_fails(ws):
    package(ws, "trolley_a", depends=["trolley_b"])
    write(ws, "src/trolley_a/include/trolley_a/core.h", "#include \"trolley_b/plain.h\"\n#include \"trolley_b/ros_b.h\"\n")
    ros_free, _, _ = run(ws, "trolley_a")
    assert len(ros_free) == 1 and "ros_b.h" in ros_free[0]


def test_transitive_ros_include_fails(ws):
    package(ws, "trolley_a", depends=["trolley_b"])
    write(ws, "src/trolley_b/include/trolley_b/sneaky.h", "#include <tf2_ros/buffer.h>\n")
    write(ws, "src/trolley_a/src/core.cpp", "#include \"trolley_b/sneaky.h\"\n")
    ros_free, _, _ = run(ws, "trolley_a")
    assert len(ros_free) == 1 and "sneaky.h" in ros_free[0] and "tf2_ros/buffer.h" in ros_free[0]


def test_undeclared_package_fails_and_test_depend_counts_in_tests_only(ws):
    package(ws, "trolley_a", depends=["roscpp"], test_depends=["rosgraph_msgs"])
    write(ws, "src/trolley_a/src/a_nodelet.cpp", "#include <ros/ros.h>\n#include <trolley_b/plain.h>\n"
          "#include <rosgraph_msgs/Clock.h>\n#include <yaml-cpp/yaml.h>\n#include <IpTNLP.hpp>\n")
    write(ws, "src/trolley_a/test/test_a.cpp", "#include <rosgraph_msgs/Clock.h>\n#include <gtest/gtest.h>\n")
    _, declared, _ = run(ws, "trolley_a")
    text = "\n".join(declared)
    assert "trolley_b/plain.h" in text and "yaml-cpp" in text and "IpTNLP.hpp" in text
    assert "a_nodelet.cpp:3" in text  # a test dependency does not cover a nodelet
    assert "test_a.cpp:1" not in text
    assert "gtest" in text  # gtest is not declared at all
    assert len(declared) == 5


def test_exported_header_needs_catkin_depends_and_depends(ws):
    package(ws, "trolley_a", depends=["trolley_b", "ipopt"])
    write(ws, "src/trolley_a/include/trolley_a/solver.h", "#include <IpTNLP.hpp>\n#include \"trolley_b/plain.h\"\n")
    _, declared, exported = run(ws, "trolley_a")
    assert declared == []
    assert len(exported) == 2
    assert "CATKIN_DEPENDS" in exported[1] and "trolley_b" in exported[1]
    assert "DEPENDS" in exported[0] and "IPOPT" in exported[0]
    package(ws, "trolley_a", depends=["trolley_b", "ipopt"], catkin_depends=["trolley_b"], depends_cmake=["IPOPT"])
    assert run(ws, "trolley_a")[2] == []

