"""What the scripts that read the source tree as text share (check-sizes.py,
check-solver-keys.py): the walk over the C++ files of some folders, the set-up error and
the command line (--root DIR, --self-test), so each script holds only its own rule.

Imported by those scripts (they run as `python3 scripts/NAME.py`, so this folder is on
the module path); not a program of its own.
"""

import argparse
import os
import sys

# The repository this module lives in: the tree a check reads unless --root names another.
REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CXX_EXTENSIONS = (".cpp", ".cc", ".hpp", ".h")


class SetupError(Exception):
    """The check cannot run (a tool, a table or a list it reads is missing or malformed):
    exit status 2, not a finding."""


def sources(root, dirs, skip=(), extensions=CXX_EXTENSIONS):
    """The files under root/D for each D in dirs whose names end in one of extensions, as
    paths relative to root, sorted folder by folder; folders named in skip (at any depth)
    are not entered."""
    out = []
    for d in dirs:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, d)):
            dirnames[:] = sorted(n for n in dirnames if n not in skip)
            for name in sorted(filenames):
                if name.endswith(extensions):
                    out.append(os.path.relpath(os.path.join(dirpath, name), root))
    return out


def main(name, doc, check, self_test):
    """The command line of a tree check: `--root DIR` (default the repository) runs
    check(DIR), `--self-test` runs self_test(); either returns the exit status. A
    SetupError is reported as `NAME: MESSAGE` on stderr, exit status 2."""
    ap = argparse.ArgumentParser(prog=name, description=doc.split("\n")[0])
    ap.add_argument("--root", default=REPO_ROOT,
                    help="the tree to check (default: the repository this script lives in)")
    ap.add_argument("--self-test", action="store_true",
                    help="show on a made-up tree that the check finds what it should")
    args = ap.parse_args()
    try:
        return self_test() if args.self_test else check(args.root)
    except SetupError as e:
        print(f"{name}: {e}", file=sys.stderr)
        return 2
