#!/usr/bin/env bash
# Regenerates the config-key table of docs/config.md from the code (`rampmerge config --keys`).
# Usage: tools/readme_keys.sh [path/to/rampmerge]   (default: build/rampmerge)
set -euo pipefail
case "${1:-}" in  # --help prints the comment block above
  -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=${1:-$here/build/rampmerge}
keys=$("$bin" config --keys)
/usr/bin/python3 - "$here/docs/config.md" "$keys" <<'PY'
import sys
path, keys = sys.argv[1], sys.argv[2]
text = open(path).read()
begin, end = "<!-- keys:begin -->", "<!-- keys:end -->"
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
new = head + begin + "\n" + keys.strip("\n") + "\n" + end + tail
tmp = path + ".tmp"
open(tmp, "w").write(new)
import os
os.replace(tmp, path)
PY
