#!/usr/bin/env python3
"""tools/check_layers.py passes on src/ and fails, naming the file and line, on a copy of src/ with
one wrong-way include added (usage: layers_test.py CHECK_LAYERS SRC_DIR)."""
import os
import shutil
import subprocess
import sys
import tempfile

check, src = sys.argv[1], sys.argv[2]
py = sys.executable


def run(tree):
    return subprocess.run([py, check, tree], capture_output=True, text=True)


r = run(src)
assert r.returncode == 0, r.stdout + r.stderr
assert "points down the pipeline" in r.stdout, r.stdout

with tempfile.TemporaryDirectory() as tmp:
    tree = os.path.join(tmp, "src")
    shutil.copytree(src, tree)
    # report may not know SUMO: an include of the bridge must fail, with the file and line
    target = os.path.join(tree, "report", "format.cpp")
    with open(target) as f:
        lines = f.read().split("\n")
    lines.insert(1, '#include "sumo/bridge.hpp"')
    with open(target, "w") as f:
        f.write("\n".join(lines))
    r = run(tree)
    assert r.returncode == 1, r.stdout + r.stderr
    assert 'report/format.cpp:2: includes "sumo/bridge.hpp" (stage sumo), but stage report does not depend on sumo' \
        in r.stdout, r.stdout
    # libsumo itself outside src/sumo/ fails too
    with open(os.path.join(tree, "env", "world.cpp"), "a") as f:
        f.write("\n#include <libsumo/libsumo.h>\n")
    r = run(tree)
    assert "env/world.cpp" in r.stdout and "only src/sumo/ may include libsumo" in r.stdout, r.stdout
    # an upstream stage reaching downstream (observation -> agent)
    with open(os.path.join(tree, "observation", "observation.hpp"), "a") as f:
        f.write('\n#include "agent/mlp.hpp"\n')
    r = run(tree)
    assert "observation/observation.hpp" in r.stdout and "stage observation does not depend on agent" in r.stdout, \
        r.stdout
    assert r.stdout.count("\n") == 3, r.stdout
print("layers_test: ok")
