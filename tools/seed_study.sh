#!/usr/bin/env bash
# A seed study: trains one config on several seeds, one after the other, each with the same episode
# budget, and tabulates each seed's best controller (finalists' pick, stall-aware) with the mean and
# a 95 % confidence interval (Student t) in OUT/study.md and OUT/study.csv.
#
# usage: tools/seed_study.sh [--config FILE] [--seeds "1 2 3 4 5"] [--episodes N] [--out DIR]
#   defaults: configs/three_vehicle.toml, seeds 1..5, the config's train.episodes, runs/seed_study
# A seed whose run folder already holds best.ckpt is kept; one that was cut short resumes.
# The published 3V study (docs/results.md) is: tools/seed_study.sh --episodes 450000
# Set RAMPMERGE_BIN to run another build than build/rampmerge (a frozen copy, say).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
config=$here/configs/three_vehicle.toml
seeds="1 2 3 4 5"
episodes=
out=$here/runs/seed_study
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
    --config) config=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --episodes) episodes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "seed_study.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
bin=${RAMPMERGE_BIN:-$here/build/rampmerge}  # RAMPMERGE_BIN: another build, e.g. a frozen copy
[ -x "$bin" ] || { echo "seed_study.sh: $bin not built (run tools/install.sh)" >&2; exit 1; }
[ -f "$config" ] || { echo "seed_study.sh: no config file '$config'" >&2; exit 1; }
mkdir -p "$out"
for s in $seeds; do
  run=$out/s$s
  if [ -f "$run/best.ckpt" ] && [ -f "$run/wall_s" ]; then
    echo "== seed $s: done already ($run)"; continue
  fi
  start=$(date +%s.%N)
  if [ -f "$run/config.toml" ]; then
    echo "== seed $s: resuming $run"
    "$bin" train --out "$run" --resume
  else
    echo "== seed $s: training $config -> $run"
    "$bin" train --config "$config" --seed "$s" --out "$run" ${episodes:+--episodes "$episodes"}
  fi
  end=$(date +%s.%N)
  # wall time of this invocation (training plus the finalists); a resumed seed counts only its tail
  /usr/bin/python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" \
    "$start" "$end" > "$run/wall_s.tmp" && mv "$run/wall_s.tmp" "$run/wall_s"
done
/usr/bin/python3 "$here/tools/study_summary.py" "$out" $(for s in $seeds; do echo "$out/s$s"; done)
