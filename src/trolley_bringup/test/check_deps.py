#!/usr/bin/env python3
"""Checks that every dependency named in any package.xml of the workspace is covered by
scripts/debian-packages.txt (the list scripts/install-deps installs), so the two cannot drift.

A key is covered when it is a workspace package, or listed in the second column of the list
(rosdep keys a Debian package provides), or is itself a Debian package name on the list.
Writes a JUnit XML file (one test case per package.xml) when --xml PATH is given.
"""
import argparse
import glob
import os
import sys
import xml.etree.ElementTree as ET

DEP_TAGS = ("depend", "build_depend", "build_export_depend", "exec_depend", "test_depend",
            "buildtool_depend", "doc_depend", "run_depend")


def load_list(path):
    debs, keys = set(), set()
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if not line:
                continue
            debs.add(line[0])
            if len(line) > 1:
                keys.update(k for k in line[1].split(",") if k)
    return debs, keys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", "..", ".."))
    ap.add_argument("--xml")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    debs, keys = load_list(os.path.join(root, "scripts", "debian-packages.txt"))
    manifests = sorted(glob.glob(os.path.join(root, "src", "*", "package.xml")))
    workspace = set()
    parsed = {}
    for m in manifests:
        tree = ET.parse(m)
        workspace.add(tree.getroot().findtext("name").strip())
        parsed[m] = tree
    cases = []
    for m, tree in parsed.items():
        missing = []
        for tag in DEP_TAGS:
            for el in tree.getroot().iter(tag):
                key = (el.text or "").strip()
                if key and key not in workspace and key not in keys and key not in debs:
                    missing.append("%s <%s>" % (key, tag))
        cases.append((os.path.relpath(m, root), missing))
    bad = [(m, miss) for m, miss in cases if miss]
    for m, miss in bad:
        print("%s: not covered by scripts/debian-packages.txt: %s" % (m, ", ".join(miss)))
    if not manifests:
        bad.append(("src", ["no package.xml found"]))
        cases.append(("src", ["no package.xml found"]))
    if args.xml:
        os.makedirs(os.path.dirname(os.path.abspath(args.xml)), exist_ok=True)
        suite = ET.Element("testsuite", name="check_deps", tests=str(len(cases)),
                           failures=str(len(bad)), errors="0")
        for m, miss in cases:
            case = ET.SubElement(suite, "testcase", classname="check_deps", name=m)
            if miss:
                ET.SubElement(case, "failure", message="uncovered dependencies").text = ", ".join(miss)
        ET.ElementTree(suite).write(args.xml)
    print("check_deps: %d package.xml files, %d with uncovered dependencies" % (len(manifests), len(bad)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
