#!/usr/bin/env python3
"""tools/check_links.py passes on the repository's pages and fails, naming page and line, on a
copy with a broken file link and a broken anchor (usage: links_test.py CHECK_LINKS ROOT)."""
import os
import shutil
import subprocess
import sys
import tempfile

check, root = sys.argv[1], os.path.abspath(sys.argv[2])
r = subprocess.run([sys.executable, check, root], capture_output=True, text=True)
assert r.returncode == 0, r.stdout + r.stderr

with tempfile.TemporaryDirectory() as tmp:
    shutil.copy(os.path.join(root, "README.md"), tmp)
    shutil.copytree(os.path.join(root, "docs"), os.path.join(tmp, "docs"))
    for d in ("configs", "tools", "src", "sumo_networks", "tests", "bench", ".ci", "cmake", "examples"):
        if os.path.isdir(os.path.join(root, d)):
            os.symlink(os.path.join(root, d), os.path.join(tmp, d))
    with open(os.path.join(tmp, "docs", "training.md"), "a") as f:
        f.write("\nSee [the gone page](gone.md) and [a missing part](testing.md#no-such-heading).\n")
    r = subprocess.run([sys.executable, check, tmp], capture_output=True, text=True)
    assert r.returncode == 1, r.stdout
    lines = r.stdout.strip().split("\n")
    assert len(lines) == 2, r.stdout
    assert lines[0].startswith("docs/training.md:") and "'gone.md' names no file" in lines[0], r.stdout
    assert "has no heading with the anchor #no-such-heading" in lines[1], r.stdout
print("links_test: ok")
