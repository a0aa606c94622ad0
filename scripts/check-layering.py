#!/usr/bin/env python3
"""No library in libs/ links a target of coupler/, cfd-node/, dem-node/ or drying-node/ (test
libs.link_no_node_target; issue 19: libs/ is the bottom layer, the nodes and the coupler
build on it, never the other way round).

Reads the link graph CMake writes at configure time (BUILD_DIR/link-graph.tsv, the
top-level CMakeLists.txt: one line per target with its folder and the targets it links,
PRIVATE, PUBLIC and INTERFACE alike) and fails naming each link from a target in libs/ to a
target defined in one of those folders. Imported targets (Eigen3::Eigen, GTest::gtest) are
not in the graph and are left aside; generator expressions such as $<LINK_ONLY:x> count as x.

    scripts/check-layering.py BUILD_DIR     check that build tree
    scripts/check-layering.py --self-test   show that the check finds such a link

Exit status: 0 clean, 1 a forbidden link, 2 no graph (configure the build first).
"""

import os
import re
import sys
import tempfile

LOWER = "libs"
UPPER = ("coupler", "cfd-node", "dem-node", "drying-node")


def read_graph(path):
    """{target: (folder, [linked names])}"""
    graph = {}
    for line in open(path, encoding="utf-8"):
        parts = line.rstrip("\n").split("\t")
        if len(parts) != 3:
            continue
        name, folder, links = parts
        names = []
        for item in links.replace(";", " ").split():
            # $<LINK_ONLY:x>, $<BUILD_INTERFACE:x>, ...: the innermost value
            while True:
                m = re.fullmatch(r"\$<[A-Za-z_]+:(.*)>", item)
                if not m:
                    break
                item = m.group(1)
            names.append(item)
        graph[name] = (folder.replace("\\", "/"), names)
    return graph


def top(folder):
    return folder.split("/")[0] if folder else ""


def check(graph_path, out=sys.stdout):
    graph = read_graph(graph_path)
    lower = [t for t, (folder, _) in graph.items() if top(folder) == LOWER]
    bad = 0
    for t in sorted(lower):
        for dep in graph[t][1]:
            if dep in graph and top(graph[dep][0]) in UPPER:
                print(f"FAIL: {t} ({graph[t][0]}) links {dep} ({graph[dep][0]})", file=out)
                bad += 1
    print(f"check-layering: {len(graph)} targets, {len(lower)} in {LOWER}/; {bad} link(s) from "
          f"{LOWER}/ up to {', '.join(UPPER)}", file=out)
    if not lower:
        print(f"FAIL: no target in {LOWER}/ (a wrong graph?)", file=out)
        return 1
    return 1 if bad else 0


def self_test():
    import io
    good = ("wurster_config\tlibs/config\t$<LINK_ONLY:yaml-cpp>\n"
            "wurster_runconfig\tlibs/runconfig\twurster_config $<LINK_ONLY:wurster_exchange>\n"
            "wurster_exchange\tlibs/exchange\tEigen3::Eigen\n"
            "wurster_coupler\tcoupler\twurster_exchange wurster_runconfig\n"
            "wurster_drying\tdrying-node\t\n")
    cases = [
        (good, 0, "0 link(s)"),
        (good + "wurster_node\tlibs/node\twurster_config;$<LINK_ONLY:wurster_coupler>\n", 1,
         "FAIL: wurster_node (libs/node) links wurster_coupler (coupler)"),
        (good + "wurster_geometry\tlibs/geometry\t$<BUILD_INTERFACE:$<LINK_ONLY:wurster_drying>>\n",
         1, "FAIL: wurster_geometry (libs/geometry) links wurster_drying (drying-node)"),
        ("wurster_coupler\tcoupler\twurster_exchange\n", 1, "no target in libs/"),
    ]
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "link-graph.tsv")
        for text, want_rc, want in cases:
            with open(path, "w") as f:
                f.write(text)
            buf = io.StringIO()
            rc = check(path, buf)
            if rc != want_rc or want not in buf.getvalue():
                print(f"self-test failed on\n{text}status {rc} (want {want_rc}), output:\n"
                      f"{buf.getvalue()}")
                return 1
    print("check-layering self-test: a libs/ target linking a coupler/ or drying-node/ target "
          "(plain, in a list, inside generator expressions) is caught; links downward, to "
          "imported targets and from the nodes pass; a graph with no libs/ target fails")
    return 0


def main():
    if len(sys.argv) == 2 and sys.argv[1] == "--self-test":
        return self_test()
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    path = os.path.join(sys.argv[1], "link-graph.tsv")
    if not os.path.exists(path):
        print(f"check-layering: {path} not found (configure the build first)")
        return 2
    return check(path)


if __name__ == "__main__":
    sys.exit(main())
