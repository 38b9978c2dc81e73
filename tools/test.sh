#!/usr/bin/env bash
# The whole test suite from a fresh clone: installs the Debian packages that are missing,
# builds (Release, tests on), then runs every test with CTest. Extra arguments go to ctest,
# e.g. `tools/test.sh -L unit` or `tools/test.sh -R Bridge`.
set -euo pipefail
case "${1:-}" in  # --help prints the comment block above
  -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$here/build"
bash "$here/tools/install.sh" --build-dir "$build"
cd "$build"
ctest --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" --timeout 600 "$@"
