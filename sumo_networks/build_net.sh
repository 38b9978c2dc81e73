#!/usr/bin/env bash
# Builds <folder>/<name>.net.xml from the plain XML beside it (<name>.nod.xml, .edg.xml, .con.xml).
# Usage: sumo_networks/build_net.sh sumo_networks/taper [output.net.xml]
# The checked-in .net.xml is this script's output; tests/scenario rebuild it and compare.
set -euo pipefail
case "${1:-}" in  # --help prints the comment block above
  -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
esac
dir=${1:?usage: build_net.sh FOLDER [OUTPUT]}
name=$(basename "$dir")
out=${2:-$name.net.xml}
command -v netconvert >/dev/null || { echo "build_net.sh: netconvert not found (Debian package sumo)" >&2; exit 1; }
for f in nod edg con; do
  [ -f "$dir/$name.$f.xml" ] || { echo "build_net.sh: missing $dir/$name.$f.xml" >&2; exit 1; }
done
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cd "$dir"
netconvert -n "$name.nod.xml" -e "$name.edg.xml" -x "$name.con.xml" \
  --no-turnarounds true --offset.disable-normalization true \
  --no-warnings true --output.street-names false -o "$out" >/dev/null
