#!/usr/bin/env python3
"""tools/check_cis.py passes on the repository's pages (and checks some CIs there), and fails,
naming page and line, on a copy with a CI computed with the wrong t (usage: cis_test.py
CHECK_CIS ROOT)."""
import os
import re
import shutil
import subprocess
import sys
import tempfile

check, root = sys.argv[1], os.path.abspath(sys.argv[2])
r = subprocess.run([sys.executable, check, root], capture_output=True, text=True)
assert r.returncode == 0, r.stdout + r.stderr
checked = int(re.search(r"the (\d+) CIs", r.stdout).group(1))
assert checked >= 30, r.stdout  # docs/results.md lists seeds beside its CIs

with tempfile.TemporaryDirectory() as tmp:
    shutil.copy(os.path.join(root, "README.md"), tmp)
    os.mkdir(os.path.join(tmp, "docs"))
    with open(os.path.join(tmp, "docs", "a.md"), "w") as f:
        # right (t = 4.303 for 3 seeds), then t = 3.182 (one degree of freedom too many), then a
        # wrong mean; 3 seeds with checkpoint notes, 2 seeds
        f.write("| x | 3,635.7 ± 469.8 [3,165.8, 4,105.5] (3,788, 3,424, 3,695) |\n")
        f.write("| y | **3,635.7 ± 347.4 [3,288.2, 3,983.1]** (3,788, 3,424, 3,695) |\n")
        f.write("z: 900.0 ± 271.3 [628.7, 1,171.3] (958 (90,010), 934 (15,001), 758 (145,015))\n")
        f.write("w: 5.0 ± 12.7 [−7.7, 17.7] (4, 6)\n")
    r = subprocess.run([sys.executable, check, tmp], capture_output=True, text=True)
    assert r.returncode == 1, r.stdout
    lines = r.stdout.strip().split("\n")
    assert len(lines) == 2, r.stdout
    assert lines[0].startswith("docs/a.md:2:") and "half-width 347.4, but 3 values give 469.8" in lines[0], r.stdout
    assert lines[1].startswith("docs/a.md:3:") and "mean 900.0, but 3 values give 883.3" in lines[1], r.stdout
print("cis_test: ok")
