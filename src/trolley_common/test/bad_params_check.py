#!/usr/bin/env python3
"""rostest: a nodelet whose configuration is invalid must refuse to load (common rules, issue 17).

For every case (one parameter set to a non-numeric string or NaN in the nodelet's private
namespace, the rest from the valid file), the test runs our spawner, trolley_common/spawn_nodelet,
as roslaunch would, and expects it to exit non-zero: onInit logged FATAL naming the key and threw,
so the manager's load_nodelet answered success = false. A positive control with the valid
configuration must load (exit 0). Parameters: ~manager, ~type, ~config_ns (where the valid
configuration is loaded), ~cases (list of "key=value" with value 'abc' or 'nan').
"""
import subprocess
import sys
import unittest

import rospy
import rostest


class BadParamsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("bad_params_check")
        cls.manager = rospy.get_param("~manager")
        cls.type = rospy.get_param("~type")
        cls.valid = rospy.get_param(rospy.get_param("~config_ns"))
        cls.cases = rospy.get_param("~cases")

    def spawn(self, name, overrides):
        rospy.set_param(name, self.valid)
        for key, value in overrides.items():
            rospy.set_param(name + "/" + key, value)
        r = subprocess.run(["rosrun", "trolley_common", "spawn_nodelet", self.type, self.manager, "__name:=" + name[1:]],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120, universal_newlines=True)
        return r.returncode, r.stdout

    def test_valid_configuration_loads(self):
        code, out = self.spawn("/valid_control", {})
        self.assertEqual(code, 0, "the valid configuration did not load: " + out)

    def test_each_bad_value_refuses_to_load(self):
        for i, case in enumerate(self.cases):
            key, text = case.split("=", 1)
            value = float("nan") if text == "nan" else text
            code, out = self.spawn("/bad_%d" % i, {key: value})
            self.assertNotEqual(code, 0, "loaded with %s = %r: %s" % (key, value, out))


if __name__ == "__main__":
    rostest.rosrun("trolley_common", "bad_params_check", BadParamsTest, sys.argv)
