#!/usr/bin/env bash
# Rebuilds this folder with the generator (usage: make.sh [OUTPUT_FOLDER], default: here).
# The output folder's name names the files, so keep it "curved" to compare.
set -euo pipefail
case "${1:-}" in  # --help prints the comment block above
  -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
exec /usr/bin/python3 "$here/../../tools/make_network" "${1:-$here}" --ramp-length 200.0 --join-angle 30.0 --ramp-radius 150.0 --acceleration-length 0.0 --taper-length 120.0 --runout 50.0 --junction-length 10.0 --junction-grid 0.25 --highway-lanes 1 --highway-in-length 800.0 --highway-out-length 1500.0 --background-flow 1200.0 --lane-width 3.5 --highway-speed 40.0 --ramp-speed 22.22 --min-ramp-path 150.0
