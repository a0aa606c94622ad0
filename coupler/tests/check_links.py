#!/usr/bin/python3
"""The coupler links no solver library (issue 19: solvers tell, the coupler does not look
inside): reads the coupler executable's link line from the build tree (build.ninja, or
link.txt with Makefiles) and fails naming each library of cfd-node, dem-node or
drying-node on it, with no exception (the contact sub-model names libs/runconfig needs
are in libs/contact_models, not in dem-node).

Usage: check_links.py BUILD_DIR [TARGET]   (TARGET default: coupler)"""
import os
import re
import sys

build = sys.argv[1]
target = sys.argv[2] if len(sys.argv) > 2 else "coupler"
SOLVER_DIRS = ("cfd-node", "dem-node", "drying-node")


def ninja_link_line():
    path = os.path.join(build, "build.ninja")
    if not os.path.exists(path):
        return None
    lines = open(path).read().split("\n")
    for i, line in enumerate(lines):
        if line.startswith(f"build bin/{target}:"):
            for follow in lines[i + 1:i + 12]:
                m = re.match(r"\s+LINK_LIBRARIES = (.*)", follow)
                if m:
                    return m.group(1)
    return None


def make_link_line():
    for root, _, files in os.walk(build):
        if root.endswith(os.path.join(f"{target}.dir")) and "link.txt" in files:
            return open(os.path.join(root, "link.txt")).read()
    return None


line = ninja_link_line() or make_link_line()
if line is None:
    print(f"no link line of {target} in {build} (build it first)")
    sys.exit(1)
libs = [t for t in line.split() if t.endswith(".a") or t.endswith(".so")]
bad = []
for lib in libs:
    parts = lib.replace("\\", "/").split("/")
    if any(d in parts for d in SOLVER_DIRS) or re.search(r"wurster_(cfd|dem|drying)", lib):
        bad.append(lib)
for lib in bad:
    print(f"FAIL: {target} links {lib}, a solver's library")
print(f"{len(libs)} libraries on the link line of {target}, {len(bad)} of a solver")
sys.exit(1 if bad else 0)
