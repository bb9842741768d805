#!/usr/bin/env python3
"""Checks that the repository explains itself.

    python3 scripts/check_references.py [ROOT]
    python3 scripts/check_references.py --self-test

Scans the tracked text files under ROOT (default: the repository this script is in; without
git, every file) and reports, one line per finding as FILE:LINE: what:
  - a reference outside the repository: a relative path that climbs above ROOT, an upper-case
    document name (NAME.md) no tracked file has, a section reference ("NAME §N") to a document
    the repository does not hold, an absolute path in prose outside the system folders;
  - a path that names a file inside the repository which does not exist (tokens such as
    `controller/servo/src/control.cpp`, resolved against ROOT, the referring file's folder and
    the include/ folders; #include lines are left to the compiler);
  - words that belong in git history, not in a description of the project as it is: in every
    file "session" and "issue #N" / "issue N" (another project's issue, "realsense-ros issue
    #2788", is a citation and passes); in documentation (docs/, every README.md) also
    "helper" and "agent".
Exit status: 0 when nothing is found, 1 otherwise (ctest: repo_references; its negative
control, repo_references_negative, plants one finding of each class and expects all of them).
"""
import os
import re
import subprocess
import sys

TEXT_EXT = (".md", ".h", ".hpp", ".cpp", ".cc", ".py", ".cmake", ".txt", ".yaml", ".yml", ".sh", ".sbatch",
            ".json", ".in", ".dict")
TOP_DIRS = ("common", "engine", "controller", "bench", "assets", "tests", "results", "python", "examples",
            "scripts", "docs", "fuzz", "cmake", ".ci")
FILE_EXT = r"(?:md|h|hpp|cpp|py|yaml|yml|cmake|sh|sbatch|png|txt|json|supp|dict)"

# A relative path that climbs out (resolved against the referring file's folder).
CLIMB = re.compile(r"(?<![\w/.])((?:\.\./)+[\w.+-]+(?:/[\w.+-]+)*)")
# A project document named without a folder (upper-case by convention: README.md, PLAN.md);
# it must be the name of some tracked file. Lower-case names are outputs (summary.md).
BARE_DOC = re.compile(r"(?<![\w/.-])([A-Z][A-Z0-9_-]+\.md)\b")
# "NAME §N": a numbered section of a document; NAME must be a tracked document (stem or name).
SECTION = re.compile(r"\b([\w.-]+)\s*§\s*\d")
# An absolute path written as prose (after a space, a backtick or a parenthesis, not inside a
# code string or after a ${VAR}); only the system's own folders are expected.
ABSOLUTE = re.compile(r"(?:^|(?<=[\s`(]))/([\w.-]+)/")
SYSTEM_DIRS = {"usr", "etc", "tmp", "dev", "proc", "sys", "bin", "sbin", "opt", "var", "lib", "lib64", "run"}


def outside_refs(root, rel, line, doc_names):
    """What in `line` points outside the repository (list of messages)."""
    out = []
    here = os.path.dirname(rel)
    for m in CLIMB.finditer(line):
        p = os.path.normpath(os.path.join(root, here, m.group(1)))
        if not p.startswith(root + os.sep):
            out.append(f"relative path that leaves the repository ({m.group(1)})")
    for m in BARE_DOC.finditer(line):
        if m.group(1) not in doc_names:
            out.append(f"names a document the repository does not have ({m.group(1)})")
    for m in SECTION.finditer(line):
        name = m.group(1)
        if name not in doc_names and name + ".md" not in doc_names and not name.lower().startswith("paper"):
            out.append(f"section of a document the repository does not have ({name} §)")
    for m in ABSOLUTE.finditer(line):
        in_string = not is_doc(rel) and line[: m.start()].count('"') % 2 == 1  # test data, messages
        if m.group(1) not in SYSTEM_DIRS and not in_string:
            out.append(f"absolute path outside the repository (/{m.group(1)}/)")
    return out


# in every file, comments included (documentation gets the stricter DIARY list)
HISTORY = [
    (re.compile(r"\bsessions?\b", re.I), "work-period word"),
    (re.compile(r"\bissue[ -]?(?:#\s*\d+|\d+)", re.I), "issue number"),
]
DIARY = [
    (re.compile(r"\bsessions?\b", re.I), "work-period word"),
    (re.compile(r"\bhelpers?\b", re.I), "who-did-the-work word"),
    (re.compile(r"\bagents?\b", re.I), "who-did-the-work word"),
    (re.compile(r"\bissue[ -]?(?:#\s*\d*|\d+)", re.I), "issue number"),
]
# a path-like token: at least one folder, a file name with a known extension
PATH = re.compile(r"(?<![\w/.<{*$-])((?:\.\./|\./)?(?:[\w.+-]+/)+[\w.+-]+\." + FILE_EXT + r")(?![\w/])")


def external_citation(line, start):
    """True for another project's issue, e.g. "realsense-ros issue #2788": the word before
    names a project (it holds a '-' or '/')."""
    words = line[:start].split()
    return bool(words) and ("-" in words[-1] or "/" in words[-1])


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True, capture_output=True).stdout
        files = [f for f in out.decode().split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for d, subdirs, names in os.walk(root):
        subdirs[:] = [s for s in subdirs if s != ".git" and not s.startswith("build")]
        files += [os.path.relpath(os.path.join(d, n), root) for n in names]
    return sorted(files)


def is_doc(rel):
    return rel.startswith("docs/") or os.path.basename(rel) == "README.md"


def include_roots(root, files):
    roots = set()
    for f in files:
        parts = f.split("/")
        if "include" in parts:
            roots.add("/".join(parts[: parts.index("include") + 1]))
    return sorted(roots)


def path_exists(root, rel, token, inc_roots):
    here = os.path.dirname(rel)
    cands = [token, os.path.join(here, token)] + [os.path.join(r, token) for r in inc_roots]
    for c in cands:
        p = os.path.normpath(os.path.join(root, c))
        if not p.startswith(os.path.abspath(root)):
            continue
        if os.path.exists(p):
            return True
    return False


def names_repo_file(token):
    t = token
    while t.startswith("../") or t.startswith("./"):
        t = t[t.index("/") + 1:]
    first = t.split("/")[0]
    return first in TOP_DIRS or token.startswith("../") or token.startswith("./")


def check(root):
    root = os.path.abspath(root)
    files = tracked_files(root)
    inc = include_roots(root, files)
    doc_names = {os.path.basename(f) for f in files if f.endswith(".md")}
    me = "scripts/check_references.py"  # its own planted examples
    findings = []
    for rel in files:
        if not rel.endswith(TEXT_EXT) or rel == me:
            continue
        path = os.path.join(root, rel)
        try:
            with open(path, encoding="utf-8") as fh:
                lines = fh.read().split("\n")
        except (UnicodeDecodeError, OSError):
            continue
        doc = is_doc(rel)
        for n, line in enumerate(lines, 1):
            found_outside = outside_refs(root, rel, line, doc_names)
            for what in found_outside:
                findings.append(f"{rel}:{n}: {what}: {line.strip()[:120]}")
            outside = bool(found_outside)
            if not doc:
                for rx, what in HISTORY:
                    m = rx.search(line)
                    if m and not external_citation(line, m.start()):
                        findings.append(f"{rel}:{n}: {what} '{m.group(0)}': {line.strip()[:120]}")
            if doc:
                for rx, what in DIARY:
                    m = rx.search(line)
                    if m:
                        findings.append(f"{rel}:{n}: {what} '{m.group(0)}' in documentation: {line.strip()[:120]}")
            if outside or line.lstrip().startswith("#include"):
                continue  # already reported; includes are the compiler's business
            for m in PATH.finditer(line):
                token = m.group(1)
                if "build" in token or token.startswith("/") or ("results/" in token and not token.endswith("README.md")):
                    continue  # outputs, not repository files
                if any(re.fullmatch(r"[A-Z]{3,}", os.path.splitext(part)[0]) and part != "README.md"
                       for part in token.split("/")):
                    continue  # a placeholder such as assets/sweeps/NAME.yaml
                if not doc and line[: m.start()].count('"') % 2 == 1:
                    continue  # a string in code (test data, user input), not a reference
                if not names_repo_file(token):
                    continue
                if not path_exists(root, rel, token, inc):
                    findings.append(f"{rel}:{n}: names a file that does not exist: {token}")
    return findings


def self_test():
    """Negative control: a temporary tree with one planted finding of each class, plus valid
    references that must pass. Returns 0 when exactly the planted findings are reported."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        def put(rel, text):
            os.makedirs(os.path.join(d, os.path.dirname(rel)), exist_ok=True)
            with open(os.path.join(d, rel), "w", encoding="utf-8") as fh:
                fh.write(text)
        put("common/include/softbench/common/geometry.h", "/// Poses (see docs/README.md).\n")
        put("docs/README.md", "# Index\nThe math: `docs/math.md`. Poses: `softbench/common/geometry.h`.\n"
            "Measured in session 4 by the tracking helper (issue #4).\n")
        put("docs/math.md", "Valid: `common/include/softbench/common/geometry.h`, `../docs/README.md`.\n"
            "Gone: `controller/servo/src/no_such_file.cpp`.\n")
        put("engine/sim/src/world.cpp", "// why: ../../../../lab/plan.md (lab §3.2)\n"
            "// and PLAN.md §3\n// see STYLE §14; docs/math.md §2 and paper §V-A pass\n// measured in session 5 (issue 4); realsense-ros issue #2788\n// data in /srv/lab/x.csv, not /usr/share\n#include \"softbench/sim/not_checked.h\"\n")
        found = check(d)
        expect = [
            ("docs/README.md:3:", "work-period word 'session'"),
            ("docs/README.md:3:", "who-did-the-work word 'helper'"),
            ("docs/README.md:3:", "issue number 'issue #4'"),
            ("docs/math.md:2:", "does not exist: controller/servo/src/no_such_file.cpp"),
            ("engine/sim/src/world.cpp:1:", "leaves the repository"),
            ("engine/sim/src/world.cpp:1:", "section of a document the repository does not have (lab"),
            ("engine/sim/src/world.cpp:2:", "document the repository does not have (PLAN.md)"),
            ("engine/sim/src/world.cpp:2:", "section of a document the repository does not have (PLAN.md"),
            ("engine/sim/src/world.cpp:3:", "section of a document the repository does not have (STYLE"),
            ("engine/sim/src/world.cpp:5:", "absolute path outside the repository (/srv/)"),
            ("engine/sim/src/world.cpp:4:", "work-period word 'session'"),
            ("engine/sim/src/world.cpp:4:", "issue number 'issue 4'"),
        ]
        ok = True
        for where, what in expect:
            if not any(f.startswith(where) and what in f for f in found):
                print(f"self-test: MISSED {where} {what}")
                ok = False
        extra = [f for f in found if not any(f.startswith(w) and t in f for w, t in expect)]
        for f in extra:
            print(f"self-test: UNEXPECTED {f}")
        print(f"self-test: {len(found)} findings on the planted tree, {len(expect)} expected")
        return 0 if ok and not extra else 1


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    findings = check(root)
    for f in findings:
        print(f)
    if findings:
        print(f"check_references: {len(findings)} finding(s)", file=sys.stderr)
        return 1
    print("check_references: no dangling references, no diary words in documentation")
    return 0


if __name__ == "__main__":
    sys.exit(main())
