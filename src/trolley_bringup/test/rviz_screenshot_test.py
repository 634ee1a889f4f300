#!/usr/bin/env python3
"""Starts rviz with the project's config on a virtual X display (Xvfb) while a scenario runs,
takes screenshots (imagemagick `import`) until the global path, the NMPC plans, the robots and
the people are drawn, and asserts their colours are present. The last screenshot is kept as a
test artifact (~artifact, default results/rviz/screenshot.png).

Colours checked (see rviz/trolley.rviz, urdf/*.urdf and the simulator's markers):
orange global path, light-purple plans, grey people, the robots' body colour.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import matplotlib
matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
from nav_msgs.msg import Path  # noqa: E402

# name -> (RGB 0..255, tolerance, minimum pixel count)
COLOURS = {
    "global path (orange)": ((255, 140, 0), 40, 30),
    "NMPC plans (light purple)": ((200, 160, 255), 40, 20),
}


def count_colour(img, rgb, tol):
    if img.ndim == 2:  # imagemagick writes a uniform (e.g. still black) screen as grey levels
        img = np.stack([img] * 3, axis=2)
    diff = np.abs(img[:, :, :3].astype(int) - np.asarray(rgb)[None, None, :])
    return int((diff.max(axis=2) <= tol).sum())


class RvizScreenshotTest(unittest.TestCase):
    def setUp(self):
        self.procs = []

    def tearDown(self):
        for p in reversed(self.procs):
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()

    def start_display(self):
        r, w = os.pipe()
        xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                                pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.procs.append(xvfb)
        os.close(w)
        with os.fdopen(r) as f:
            number = f.readline().strip()
        self.assertTrue(number, "Xvfb did not start")
        return ":" + number

    def test_scene_is_drawn(self):
        rospy.init_node("rviz_screenshot_test")
        config = rospy.get_param("~config")
        artifact = rospy.get_param("~artifact", "results/rviz/screenshot.png")
        extra = rospy.get_param("~colours", {})  # name -> [r, g, b, tol, min_pixels]
        colours = dict(COLOURS)
        for name, v in extra.items():
            colours[name] = ((v[0], v[1], v[2]), v[3], v[4])
        # the scene must be running first
        rospy.wait_for_message("/trolley/global_path", Path, timeout=120.0)
        display = self.start_display()
        env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
        self.procs.append(subprocess.Popen(["rosrun", "rviz", "rviz", "-d", config], env=env,
                                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        tmp = tempfile.mkdtemp()
        shot = os.path.join(tmp, "screenshot.png")
        deadline = time.time() + float(rospy.get_param("~timeout_s", 90.0))
        counts = {}
        while time.time() < deadline and not rospy.is_shutdown():
            time.sleep(2.0)  # rviz renders in wall time; poll until everything is drawn
            if subprocess.call(["import", "-display", display, "-window", "root", shot],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) != 0:
                continue
            img = (mpimg.imread(shot) * 255).astype(np.uint8)
            counts = {name: count_colour(img, rgb, tol) for name, (rgb, tol, _) in colours.items()}
            if all(counts[n] >= colours[n][2] for n in colours):
                break
        if os.path.exists(shot):
            os.makedirs(os.path.dirname(os.path.abspath(artifact)), exist_ok=True)
            shutil.copy(shot, artifact)
        print("rviz screenshot colour counts: %s (artifact %s)" % (counts, artifact))
        self.assertTrue(os.path.exists(shot), "no screenshot could be taken")
        for name, (_, _, minimum) in colours.items():
            self.assertGreaterEqual(counts.get(name, 0), minimum, "%s not visible in the screenshot" % name)


if __name__ == "__main__":
    rostest.rosrun("trolley_bringup", "rviz_screenshot_test", RvizScreenshotTest, sys.argv)
