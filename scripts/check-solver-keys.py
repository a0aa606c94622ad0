#!/usr/bin/env python3
"""The coupler reads no key of a solver's inside (test coupler.reads_no_solver_keys; issue 19,
"solvers tell, the coupler does not look inside").

Scans the C++ sources of coupler/ and libs/exchange/ (tests/ aside) for string literals
that are config keys of a solver's section, cfd.*, dem.* or drying.*, and for literals that
name a gas backend or a drying model (the names are read from their registration tables,
libs/cfd_backends' backend_table.hpp and libs/drying_models' drying_models.hpp, so a new backend or model
is covered without editing this script). Each solver tells the coupler what it needs in its
Ready message instead (GasFields for cfd-node, DryingState.report for drying-node).

Allowed, each with its reason:
    drying.enabled   the coupler decides whether to start and await a drying-node
    dem.substeps     the scheme's DEM steps per coupling step, which the coupler sends in
                     every DemAdvance (the DEM does not choose it)

    scripts/check-solver-keys.py              check the repository this script lives in
    scripts/check-solver-keys.py --root DIR   check another tree (same layout)
    scripts/check-solver-keys.py --self-test  show that the check finds each kind of read

Exit status: 0 clean, 1 a forbidden literal found, 2 set-up error (a table not found).
"""

import os
import re
import sys
import tempfile

from tree_check import SetupError, main, sources

SCANNED = ("coupler", os.path.join("libs", "exchange"))
SKIP = ("tests",)
ALLOWED = {"drying.enabled", "dem.substeps"}
TABLES = (
    (os.path.join("libs", "cfd_backends", "include", "wurster", "cfd", "backend_table.hpp"),
     "BackendInfo"),
    (os.path.join("libs", "drying_models", "include", "wurster", "drying", "drying_models.hpp"),
     "ModelInfo"),
)
KEY = re.compile(r'"((?:cfd|dem|drying)\.[A-Za-z0-9_.]*)"')
LITERAL = re.compile(r'"([A-Za-z0-9_]+)"')


def registered_names(root):
    """The names of the gas backends and drying models, from their tables."""
    names = set()
    for rel, info in TABLES:
        path = os.path.join(root, rel)
        if not os.path.exists(path):
            raise SetupError(f"{rel} not found (the table of names this check reads)")
        found = re.findall(r"visit\(\s*" + info + r'\{\s*"([A-Za-z0-9_]+)"', open(path).read())
        if not found:
            raise SetupError(f"no {info}{{\"name\", ...}} entry found in {rel}")
        names.update(found)
    return names


def strip_comments(line, in_block):
    """The line without // and /* */ comments (a string holding them is rare enough here)."""
    out = ""
    i = 0
    while i < len(line):
        if in_block:
            end = line.find("*/", i)
            if end < 0:
                return out, True
            i, in_block = end + 2, False
        elif line.startswith("//", i):
            break
        elif line.startswith("/*", i):
            in_block = True
            i += 2
        else:
            out += line[i]
            i += 1
    return out, in_block


def check(root, out=sys.stdout):
    names = registered_names(root)
    bad = 0
    files = sources(root, SCANNED, SKIP)
    for rel in files:
        in_block = False
        for no, raw in enumerate(open(os.path.join(root, rel), encoding="utf-8"), 1):
            code, in_block = strip_comments(raw, in_block)
            for key in KEY.findall(code):
                if key not in ALLOWED:
                    print(f"{rel}:{no}: reads solver key '{key}'", file=out)
                    bad += 1
            for lit in LITERAL.findall(code):
                if lit in names:
                    print(f"{rel}:{no}: names the backend or model '{lit}'", file=out)
                    bad += 1
    print(f"check-solver-keys: {len(files)} files in {', '.join(SCANNED)}; "
          f"{len(names)} backend and model names; {bad} forbidden literal(s)", file=out)
    return 1 if bad else 0


def self_test():
    import io
    import shutil
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as root:
        for rel, _ in TABLES:
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            shutil.copy(os.path.join(here, rel), os.path.join(root, rel))
        os.makedirs(os.path.join(root, "coupler", "src"))
        os.makedirs(os.path.join(root, "coupler", "tests"))
        src = os.path.join(root, "coupler", "src", "a.cpp")
        with open(os.path.join(root, "coupler", "tests", "t.cpp"), "w") as f:
            f.write('auto m = cfg.get_string("drying.model");\n')  # tests are left aside
        fine = ('bool on = cfg.get_bool("drying.enabled");  // not "drying.model"\n'
                'int n = cfg.get_int("dem.substeps");\n/* cfg.get("cfd.fv.cells") */\n'
                'add_phases(t, "dem", x);\n')
        cases = [
            (fine, 0, []),
            (fine + 'x = cfg.get_string("drying.model") == "film";\n', 1,
             ["a.cpp:5: reads solver key 'drying.model'", "a.cpp:5: names the backend or model 'film'"]),
            (fine + 'y = cfg.get_double("cfd.fv.inlet_temperature");\n', 1,
             ["reads solver key 'cfd.fv.inlet_temperature'"]),
            (fine + 'z = cfg.get_double("dem.particle.diameter");\n', 1,
             ["reads solver key 'dem.particle.diameter'"]),
            (fine + 'if (b == "fv") {}\n', 1, ["names the backend or model 'fv'"]),
        ]
        for text, want_rc, want in cases:
            with open(src, "w") as f:
                f.write(text)
            buf = io.StringIO()
            rc = check(root, buf)
            got = buf.getvalue()
            if rc != want_rc or not all(w in got for w in want) or "t.cpp" in got:
                print(f"self-test failed on\n{text}status {rc} (want {want_rc}), output:\n{got}")
                return 1
        os.remove(os.path.join(root, TABLES[1][0]))
        try:
            check(root, io.StringIO())
            print("self-test failed: a missing table of names was not a set-up error")
            return 1
        except SetupError:
            pass
    print("check-solver-keys self-test: a drying-model, cfd-backend and dem key, a model name "
          "and a backend name are each caught; the allowed keys, comments and tests/ pass; a "
          "missing table is a set-up error")
    return 0


if __name__ == "__main__":
    sys.exit(main("check-solver-keys", __doc__, check, self_test))
