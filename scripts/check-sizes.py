#!/usr/bin/env python3
"""The size check (test style.sizes; issue 19's size rules).

In coupler/, cfd-node/, dem-node/, drying-node/ and libs/exchange/ (the coupler's kernels,
moved out of coupler/; their tests/ and bench/ folders aside;
generated code lives in the build tree, not there) no C++ source or header is over
800 lines and no function is over 120 lines. A function's length is counted from the first
line of its definition (the line that names it) to its closing brace, both included; a
lambda is counted within the function that holds it and, when it is itself over the limit,
on its own. Function extents come from Universal Ctags (package universal-ctags), which
reads the text and needs no build.

Exceptions are listed in scripts/size-exceptions.txt, one a line, each with its reason:

    PATH                    REASON     a file allowed over 800 lines
    PATH:QUALIFIED::NAME    REASON     a function allowed over 120 lines (all its overloads)

The check fails on any file or function over its limit that is not listed, on an entry
without a reason, and on an entry that is no longer over its limit (remove it then).

    scripts/check-sizes.py              check the repository this script lives in
    scripts/check-sizes.py --root DIR   check another tree (same layout)
    scripts/check-sizes.py --self-test  show that the check finds an over-long file and
                                        function and a stale entry in a made-up tree

Exit status: 0 clean, 1 violations, 2 set-up error (ctags missing, bad exception list).
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile

from tree_check import SetupError, main, sources

# libs/exchange: the coupler's exchange kernels, moved out of coupler/ (the rules moved with
# them).
DIRS = ("coupler", "cfd-node", "dem-node", "drying-node", os.path.join("libs", "exchange"))
SKIP = ("tests", "bench")  # folders inside DIRS the rules leave aside
MAX_FILE_LINES = 800
MAX_FUNCTION_LINES = 120
EXCEPTIONS = os.path.join("scripts", "size-exceptions.txt")


def find_ctags():
    exe = os.environ.get("CTAGS") or shutil.which("ctags-universal") or shutil.which("ctags")
    if not exe:
        raise SetupError("ctags not found (scripts/install-deps.sh installs universal-ctags)")
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    if "Universal Ctags" not in version:
        raise SetupError(f"{exe} is not Universal Ctags (needed for function end lines)")
    return exe


def functions(root, files, ctags):
    """(path, qualified name, first line, last line) of every function definition."""
    if not files:
        return []
    cmd = [ctags, "--output-format=json", "--fields=+neS", "--kinds-C++=f",
           "--language-force=C++", "-o", "-"] + files
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SetupError(f"ctags failed: {proc.stderr.strip()}")
    out = []
    for line in proc.stdout.splitlines():
        tag = json.loads(line)
        if tag.get("_type") != "tag" or tag.get("kind") != "function" or "end" not in tag:
            continue
        name = tag["name"]
        scope = tag.get("scope", "")
        if name.startswith("__anon"):
            name = "<lambda>"
        # Anonymous namespaces and lambdas have generated names: leave them out of the key.
        parts = [p for p in scope.split("::") if p and not p.startswith("__anon")]
        out.append((tag["path"], "::".join(parts + [name]), tag["line"], tag["end"]))
    return out


def read_exceptions(path):
    entries = {}
    if not os.path.exists(path):
        return entries
    with open(path, encoding="utf-8") as f:
        for n, raw in enumerate(f, 1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            key, _, reason = line.partition(" ")
            if not reason.strip():
                raise SetupError(f"{path}:{n}: entry '{key}' has no reason; write why it is "
                                 f"allowed after the entry")
            if key in entries:
                raise SetupError(f"{path}:{n}: entry '{key}' is listed twice")
            entries[key] = (n, reason.strip())
    return entries


def check(root, out=sys.stdout):
    ctags = find_ctags()
    files = sources(root, DIRS, SKIP)
    exceptions = read_exceptions(os.path.join(root, EXCEPTIONS))
    over = {}  # key -> message
    for path in files:
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            n = sum(1 for _ in f)
        if n > MAX_FILE_LINES:
            over[path] = f"{path}:1: file has {n} lines (limit {MAX_FILE_LINES})"
    longest = {}
    for path, name, first, last in functions(root, files, ctags):
        n = last - first + 1
        if n > MAX_FUNCTION_LINES:
            key = f"{path}:{name}"
            if n > longest.get(key, 0):
                longest[key] = n
                over[key] = (f"{path}:{first}: function {name} has {n} lines "
                             f"(limit {MAX_FUNCTION_LINES})")
    bad = 0
    for key in sorted(over):
        if key in exceptions:
            print(f"  allowed ({EXCEPTIONS}:{exceptions[key][0]}): {over[key]}", file=out)
        else:
            print(f"{over[key]} [not in {EXCEPTIONS}]", file=out)
            bad += 1
    for key, (n, _) in sorted(exceptions.items(), key=lambda kv: kv[1][0]):
        if key not in over:
            print(f"{EXCEPTIONS}:{n}: '{key}' is no longer over its limit (or does not exist); "
                  f"remove the entry", file=out)
            bad += 1
    print(f"check-sizes: {len(files)} files in {', '.join(DIRS)}; "
          f"{len(over)} over the limits, {len(over) - sum(k in exceptions for k in over)} "
          f"of them not listed; {bad} problems", file=out)
    return 1 if bad else 0


def self_test():
    """A made-up tree with one long file, one long function and one stale entry."""
    import io
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "coupler", "src"))
        os.makedirs(os.path.join(root, "coupler", "tests"))
        os.makedirs(os.path.join(root, "scripts"))
        body = "".join(f"  x += {i};\n" for i in range(MAX_FUNCTION_LINES - 2))
        with open(os.path.join(root, "coupler", "src", "fit.cpp"), "w") as f:
            # exactly at the limit: 1 signature line + body + closing brace = 120 lines
            f.write("namespace a {\nint fits(int x) {\n" + body[: -len("  x += 117;\n")] +
                    "  return x;\n}\n}  // namespace a\n")
        with open(os.path.join(root, "coupler", "src", "long.cpp"), "w") as f:
            f.write("namespace a {\nstruct S {\n  int too_long(int x);\n};\n"
                    "int S::too_long(int x) {\n" + body + "  return x;\n}\n}\n")
            f.write("// filler\n" * MAX_FILE_LINES)
        with open(os.path.join(root, "coupler", "tests", "t.cpp"), "w") as f:
            f.write("// filler\n" * (MAX_FILE_LINES + 5))  # tests are left aside
        cases = [
            ("", 1, ["coupler/src/long.cpp:1: file has", "function a::S::too_long has 121 lines"]),
            ("coupler/src/long.cpp  whole on purpose\n"
             "coupler/src/long.cpp:a::S::too_long  whole on purpose\n", 0, ["allowed"]),
            ("coupler/src/long.cpp  whole\ncoupler/src/long.cpp:a::S::too_long  whole\n"
             "coupler/src/fit.cpp:a::fits  stale\n", 1, ["'coupler/src/fit.cpp:a::fits' is no longer"]),
        ]
        for listed, want_rc, want_text in cases:
            with open(os.path.join(root, EXCEPTIONS), "w") as f:
                f.write(listed)
            buf = io.StringIO()
            rc = check(root, buf)
            text = buf.getvalue()
            if rc != want_rc or not all(w in text for w in want_text) or "tests/t.cpp" in text \
                    or "fit.cpp:2" in text:
                print(f"self-test failed with exception list {listed!r}: status {rc} "
                      f"(want {want_rc}), output:\n{text}")
                return 1
        with open(os.path.join(root, EXCEPTIONS), "w") as f:
            f.write("coupler/src/long.cpp\n")
        try:
            check(root, io.StringIO())
            print("self-test failed: an entry without a reason was accepted")
            return 1
        except SetupError:
            pass
    print("check-sizes self-test: an over-long file and function, a stale entry and an entry "
          "without a reason are each caught; a function of exactly 120 lines and tests/ pass")
    return 0


if __name__ == "__main__":
    sys.exit(main("check-sizes", __doc__, check, self_test))
