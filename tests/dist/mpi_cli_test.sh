#!/usr/bin/env bash
# The MPI claims of docs/training.md and docs/testing.md, end to end with SUMO:
#   1. `mpirun -n 3 rampmerge test` writes the same result files, byte for byte, as --jobs 1;
#   2. `mpirun -n 2 rampmerge train` run twice gives the same metrics.csv and checkpoints (and
#      `mpirun -n 3`, whose checkpoint `rampmerge test` reads);
#   3. kill -9 of one rank stops the job within seconds, and --resume under mpirun continues
#      bit-exactly (the finished run equals the uninterrupted one);
#   4. a parallel-training checkpoint is refused by a single-process --resume, and the wrong rank
#      count is refused, each with a message naming the file.
# usage: mpi_cli_test.sh RAMPMERGE_BIN MPIEXEC SOURCE_DIR
set -euo pipefail
bin=$1; mpiexec=$2; src=$3
mpirun=("$mpiexec" --allow-run-as-root --oversubscribe)
work=$(mktemp -d /tmp/rampmerge_mpi_test.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || fail "$1 and $2 differ"; }

cat > small.toml <<TOML
seed = 5
[scene]
kind = "three_vehicle"
network = "$src/sumo_networks/taper"
[test]
ramp_lengths_m = [20.0, 60.0, 100.0]
differentials_m = [-10.0, 0.0, 10.0]
gaps_m = [5.0, 15.0]
random_episodes = 3
[train]
episodes = 900
checkpoint_every = 300
eval_grid_fraction = 0.0
progress_interval_s = 0
[learner]
replay_capacity = 5000
TOML

# 1. the test across ranks equals one process; a trained ego with its own reactive traffic
"$bin" train --config small.toml --out single --episodes 300 > single.log 2>&1 || { cat single.log; fail "train"; }
ego="checkpoint:single/best.ckpt"
[ -f single/best.ckpt ] || ego="checkpoint:single/resume.ckpt"
"$bin" test --config small.toml --ego "$ego" --out j1 --jobs 1 > j1.log 2>&1 || { cat j1.log; fail "test --jobs 1"; }
"${mpirun[@]}" -n 3 "$bin" test --config small.toml --ego "$ego" --out m3 > m3.log 2>&1 || { cat m3.log; fail "mpirun test"; }
for f in collisions.csv summary.json tables.md bounds.csv; do same "j1/$f" "m3/$f"; done
grep -q '"ranks": 3' m3/run.json || fail "run.json does not record 3 ranks"
grep -q ',reactive,' j1/collisions.csv || fail "no reactive traffic in the test"
echo "ok: mpirun -n 3 test == --jobs 1"

# 2. parallel training reproduces itself
for d in a b; do
  "${mpirun[@]}" -n 2 "$bin" train --config small.toml --out "t$d" --round-steps 40 > "t$d.log" 2>&1 || { cat "t$d.log"; fail "mpirun train $d"; }
done
same ta/metrics.csv tb/metrics.csv
same ta/resume.ckpt tb/resume.ckpt
for c in ta/checkpoints/*.ckpt; do same "$c" "tb/checkpoints/$(basename "$c")"; done
rows=$(($(wc -l < ta/metrics.csv) - 1))
[ "$rows" -ge 900 ] || fail "metrics.csv has $rows rows, fewer than the 900 episodes"
# one row per episode, numbered 1.. in order
awk -F, 'NR > 1 && $1 != NR - 1 { exit 1 }' ta/metrics.csv || fail "metrics.csv episodes are not 1..n in order"
[ "$(ls ta/checkpoints | wc -l)" -ge 3 ] || fail "fewer than 3 checkpoints"
echo "ok: mpirun -n 2 train twice: identical"

# 2b. with 3 ranks (rank 2 a collector only) too, and its checkpoint reads as any other
for d in a b; do
  "${mpirun[@]}" -n 3 "$bin" train --config small.toml --out "n3$d" --round-steps 40 --episodes 300 > "n3$d.log" 2>&1 || { cat "n3$d.log"; fail "mpirun -n 3 train $d"; }
done
same n3a/metrics.csv n3b/metrics.csv
same n3a/resume.ckpt n3b/resume.ckpt
[ "$(($(wc -l < n3a/metrics.csv) - 1))" -ge 300 ] || fail "the 3-rank run has fewer than 300 episodes"
"$bin" test --config small.toml --ego checkpoint:n3a/resume.ckpt --traffic-checkpoint n3a/resume.ckpt --out n3t > n3t.log 2>&1 || { cat n3t.log; fail "test of a 3-rank checkpoint"; }
echo "ok: mpirun -n 3 train twice: identical; its checkpoint tests"

# 3. kill -9 one rank mid-run: the job stops within seconds; --resume is bit-exact
"${mpirun[@]}" -n 2 "$bin" train --config small.toml --out tk --round-steps 40 --episodes 900 > tk.log 2>&1 &
job=$!
for _ in $(seq 1 600); do
  [ -n "$(ls tk/checkpoints 2>/dev/null)" ] && break
  sleep 0.05
done
[ -n "$(ls tk/checkpoints 2>/dev/null)" ] || fail "no checkpoint appeared"
victim=$(pgrep -f "^$bin train --config small.toml --out tk" | tail -1)
[ -n "$victim" ] || fail "no rank to kill (the run finished too fast)"
start=$(date +%s%N)
kill -9 "$victim"
if wait "$job"; then fail "mpirun exited 0 after a rank was killed"; fi
elapsed_ms=$((($(date +%s%N) - start) / 1000000))
[ "$elapsed_ms" -lt 10000 ] || fail "the job took $elapsed_ms ms to stop"
pgrep -f "^$bin train --config small.toml --out tk" >/dev/null && fail "a rank outlived the job"
"${mpirun[@]}" -n 2 "$bin" train --out tk --resume --round-steps 40 > tk2.log 2>&1 || { cat tk2.log; fail "resume"; }
grep -q "resuming" tk2.log || fail "the resume did not say where it resumed from"
same ta/metrics.csv tk/metrics.csv
same ta/resume.ckpt tk/resume.ckpt
echo "ok: kill -9 of a rank stopped the job in $elapsed_ms ms; --resume is bit-exact"

# 3b. killed before its first checkpoint: --resume starts from episode 0 and equals a run never
# killed (and its checkpoints resume: they record 2 ranks)
sed -e 's/^episodes = 900/episodes = 3000/' -e 's/^checkpoint_every = 300/checkpoint_every = 3000/' small.toml > late.toml
"${mpirun[@]}" -n 2 "$bin" train --config late.toml --out lr --round-steps 40 > lr.log 2>&1 || { cat lr.log; fail "train late.toml"; }
"${mpirun[@]}" -n 2 "$bin" train --config late.toml --out lk --round-steps 40 > lk.log 2>&1 &
job=$!
for _ in $(seq 1 600); do
  [ "$(wc -l < lk/metrics.csv 2>/dev/null || echo 0)" -ge 2 ] && break
  sleep 0.05
done
victim=$(pgrep -f "^$bin train --config late.toml --out lk" | tail -1)
[ -n "$victim" ] || fail "no rank to kill in the late-checkpoint run"
kill -9 "$victim"
if wait "$job"; then fail "mpirun exited 0 after a rank was killed"; fi
[ -z "$(ls lk/checkpoints 2>/dev/null)" ] || fail "the late-checkpoint run wrote a checkpoint before the kill"
"${mpirun[@]}" -n 2 "$bin" train --out lk --resume --round-steps 40 > lk2.log 2>&1 || { cat lk2.log; fail "resume without a checkpoint"; }
grep -q "no checkpoint yet" lk2.log || { cat lk2.log; fail "the resume did not say it starts afresh"; }
same lr/metrics.csv lk/metrics.csv
same lr/resume.ckpt lk/resume.ckpt
"${mpirun[@]}" -n 2 "$bin" train --out lk --resume --round-steps 40 > lk3.log 2>&1 || { cat lk3.log; fail "resume of the finished run"; }
echo "ok: killed before its first checkpoint, --resume starts afresh and is exact"

# 4. refusals
if "$bin" train --out ta --resume > r1.log 2>&1; then fail "single-process resume of a parallel run"; fi
grep -q "ta/resume.ckpt.*parallel run" r1.log || { cat r1.log; fail "message does not name the file"; }
if "${mpirun[@]}" -n 3 "$bin" train --out ta --resume --round-steps 40 > r2.log 2>&1; then fail "resume with 3 ranks"; fi
grep -q "written by 2 ranks; resume with mpirun -n 2" r2.log || { cat r2.log; fail "rank count message"; }
if "${mpirun[@]}" -n 2 "$bin" test --config small.toml --ego constant --out m2 --jobs 2 > r3.log 2>&1; then fail "--jobs under mpirun"; fi
grep -q "under mpirun" r3.log || { cat r3.log; fail "--jobs message"; }
echo "ok: refusals"
