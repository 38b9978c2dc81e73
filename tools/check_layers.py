#!/usr/bin/env python3
"""Checks that every #include in src/ points down the pipeline.

Usage: tools/check_layers.py [SRC_DIR]   (default: the src/ beside this script's folder)

Each stage of src/ is a CMake library (src/<folder>/CMakeLists.txt: rampmerge_add_module(name
SOURCES ... DEPS ... PRIVATE_DEPS ...)). A file of a module may include its own module's headers
and those of the modules it depends on, directly or through others. A folder may define several
modules; a file belongs to the module that lists it (a header to the module that lists its .cpp),
else to the module named after the folder. libsumo's headers may be included only by the sumo
stage, and MPI's only by the dist stage. Prints one line per wrong-way include,
"file:line: ...", and exits 1 if there is any.
Runs with the standard library only (Debian's /usr/bin/python3).
"""
import os
import re
import sys

MODULE_RE = re.compile(r"rampmerge_add_module\((\w+)(.*?)\)", re.S)
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def fail(msg):
    sys.exit(f"check_layers: {msg}")


def read_modules(src):
    """{module: {"folder", "files", "deps"}} from every src/<folder>/CMakeLists.txt."""
    modules = {}
    for folder in sorted(os.listdir(src)):
        cml = os.path.join(src, folder, "CMakeLists.txt")
        if not os.path.isfile(cml):
            continue
        with open(cml) as f:
            text = re.sub(r"#.*", "", f.read())
        for name, body in MODULE_RE.findall(text):
            words = body.split()
            files, deps, mode = set(), set(), None
            for w in words:
                if w in ("SOURCES", "DEPS", "PRIVATE_DEPS"):
                    mode = w
                elif mode == "SOURCES":
                    files.add(os.path.splitext(w)[0])
                elif w.startswith("rampmerge_"):
                    deps.add(w[len("rampmerge_"):])
            modules[name] = {"folder": folder, "files": files, "deps": deps}
    if not modules:
        fail(f"no rampmerge_add_module() found under {src}")
    return modules


def closure(modules):
    """{module: every module it may include, itself too}."""
    out = {}

    def walk(m, seen):
        for d in modules[m]["deps"]:
            if d not in modules:
                continue  # an interface target (warnings, options)
            if d not in seen:
                seen.add(d)
                walk(d, seen)
        return seen

    for m in modules:
        out[m] = walk(m, {m})
    return out


def owner(modules, folder, stem):
    """The module a file of `folder` named `stem` (no extension) belongs to."""
    for name, m in modules.items():
        if m["folder"] == folder and stem in m["files"]:
            return name
    if folder in modules:
        return folder
    named = [n for n, m in modules.items() if m["folder"] == folder]
    return named[0] if len(named) == 1 else None


def check(src):
    modules = read_modules(src)
    allowed = closure(modules)
    problems = []
    for folder in sorted(os.listdir(src)):
        path = os.path.join(src, folder)
        if not os.path.isdir(path):
            continue
        for name in sorted(os.listdir(path)):
            if not name.endswith((".hpp", ".cpp", ".hpp.in", ".h")):
                continue
            me = owner(modules, folder, name.split(".")[0])
            if me is None:
                continue  # (the executable's main.cpp and the like: they may wire anything)
            file = os.path.join(path, name)
            with open(file) as f:
                for lineno, line in enumerate(f, 1):
                    m = INCLUDE_RE.match(line)
                    if not m:
                        continue
                    target = m.group(2)
                    where = f"{os.path.relpath(file, os.path.dirname(src))}:{lineno}"
                    if target.startswith("libsumo/") and me != "sumo":
                        problems.append(f"{where}: includes <{target}>, but only src/sumo/ may include libsumo")
                        continue
                    if target in ("mpi.h", "mpi.hpp") and me != "dist":
                        problems.append(f"{where}: includes <{target}>, but only src/dist/ may call MPI")
                        continue
                    if m.group(1) != '"' or "/" not in target:
                        continue
                    tfolder = target.split("/")[0]
                    if tfolder == "rampmerge":  # the generated version header belongs to core
                        theirs = "core"
                    elif os.path.isdir(os.path.join(src, tfolder)):
                        theirs = owner(modules, tfolder, os.path.basename(target).split(".")[0])
                    else:
                        continue
                    if theirs is not None and theirs not in allowed[me]:
                        problems.append(f"{where}: includes \"{target}\" (stage {theirs}), but stage {me} does not "
                                        f"depend on {theirs}: includes must point down the pipeline")
    return problems


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
    src = os.path.abspath(src)
    if not os.path.isdir(src):
        fail(f"{src} is not a folder")
    problems = check(src)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} wrong-way include(s)", file=sys.stderr)
        return 1
    print(f"check_layers: every include of {src} points down the pipeline")
    return 0


if __name__ == "__main__":
    sys.exit(main())
