#!/usr/bin/env python3
"""Every document a source, config or doc file cites must be in the repository (issue 18).

Scans the tracked text files (source, configs, scripts, docs) for
  1. cited Markdown files: any token ending in `.md` (`docs/models/drag.md`, `README.md`,
     `../configs/README.md`, `[x](gas.md#tests)`); a token resolves when the file exists
     relative to the citing file's folder, to one of its parent folders, or to the
     repository root. `physics.md` and `wurster-cases.md`, design notes that were never in
     the repository, therefore fail.
  2. paths that exist only on a developer's machine: `shared/spec`, `/work/...` (except
     `/work/wurster`, the folder docker/run-tests.sh makes inside its container) and, in
     Markdown and in comments, `/tmp/...` (code may create files under /tmp; the ZeroMQ
     endpoint examples `ipc:///tmp/...` are endpoints, not machine paths).
Prints file:line: what for each problem and exits 1 if there is any.

Not scanned: `*/bench/results/` (timestamped outputs of benchmark scripts, kept as records
of runs on the machine that made them, not documentation) and files that are not text.

Usage: check_citations.py [REPO_ROOT]   (default: the folder above this script)
"""
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
TEXT_EXT = {".cpp", ".hpp", ".h", ".c", ".py", ".sh", ".yaml", ".yml", ".md", ".txt", ".toml",
            ".proto", ".json", ".in", ".cmake", ".html", ".cfg", ".ini", ".dict"}
TEXT_NAMES = {"CMakeLists.txt", "Containerfile", "Dockerfile", "wurster-plots", ".gitignore"}
SKIP = re.compile(r"(^|/)bench/results/")

MD = re.compile(r"(?<![\w*./-])((?:\.\.?/)*[\w][\w./-]*\.md)(?![\w])")
WORK = re.compile(r"(?<![\w.])/work/(?!wurster\b)[\w.-]+")
SPEC = re.compile(r"shared/spec")
TMP = re.compile(r"(?<![\w/])/tmp/[\w.-]+")
COMMENT = re.compile(r"(^|\s)(#|//|/\*|\*|;)")  # where a comment may start on a line


def tracked_files():
    try:
        out = subprocess.run(["git", "-C", ROOT, "ls-files", "-z"], capture_output=True,
                             check=True).stdout.decode()
        files = [f for f in out.split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []  # not a git checkout (e.g. a copied tree): walk it, leaving out build outputs
    for d, dirs, names in os.walk(ROOT):
        dirs[:] = [x for x in dirs if not (x.startswith(".") or x.startswith("build") or x == "runs"
                                           or x == "__pycache__")]
        files += [os.path.relpath(os.path.join(d, n), ROOT) for n in names]
    return files


def is_text(rel):
    base = os.path.basename(rel)
    return base in TEXT_NAMES or os.path.splitext(base)[1] in TEXT_EXT


def resolves(rel, target):
    target = target.split("#")[0]
    d = os.path.dirname(rel)
    while True:
        if os.path.isfile(os.path.normpath(os.path.join(ROOT, d, target))):
            return True
        if not d:
            return False
        d = os.path.dirname(d)


def in_url(line, start):
    word = line[:start].split()[-1:] or [""]
    return "://" in word[0] or (line[:start].endswith("(") and "](http" in line[:start][-200:])


def check(rel):
    problems = []
    try:
        with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
            lines = f.read().split("\n")
    except (UnicodeDecodeError, FileNotFoundError, IsADirectoryError):
        return problems
    markdown = rel.endswith(".md")
    for n, line in enumerate(lines, 1):
        for m in MD.finditer(line):
            if in_url(line, m.start()) or resolves(rel, m.group(1)):
                continue
            problems.append(f"{rel}:{n}: cites {m.group(1)}, which is not in the repository")
        for m in list(WORK.finditer(line)) + list(SPEC.finditer(line)):
            problems.append(f"{rel}:{n}: names {m.group(0)}, a path outside the repository")
        for m in TMP.finditer(line):
            if line[:m.start()].endswith("ipc://"):
                continue
            c = COMMENT.search(line)
            if markdown or (c is not None and c.start() <= m.start()):
                problems.append(f"{rel}:{n}: names {m.group(0)}, a path on one machine")
    return problems


def main():
    files = [f for f in tracked_files() if is_text(f) and not SKIP.search(f)
             and os.path.abspath(os.path.join(ROOT, f)) != os.path.abspath(__file__)]
    problems = [p for f in sorted(files) for p in check(f)]
    for p in problems:
        print(p)
    print(f"check_citations: {len(files)} files scanned, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
