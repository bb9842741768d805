#!/usr/bin/env bash
# Slurm for real, on this machine: starts a private single-node Slurm on localhost (munged,
# slurmctld, slurmd, each with its own key, config, state, spool and log under a temp dir, on
# free ports), submits the shipped job-array script scripts/slurm/sweep-array.sbatch with two
# shards of the `smoke` sweep plus scripts/slurm/sweep-merge.sbatch with --dependency=afterok,
# waits (bounded), and compares the merged sweep.csv with an unsharded run's (timing columns
# aside); and scripts/slurm/suite-array.sbatch with two shards of tests/bench/suite_kill.yaml
# plus its final --resume job, which must give the complete suite table. The daemons it
# started are stopped by PID on every exit path.
# Usage: bash scripts/slurm-smoke.sh [SOFTBENCH [WORKDIR]]     (run from anywhere; as root)
# Exit: 0 pass, 1 fail, 77 skip (slurm-wlm / munge not installed: scripts/install-deps.sh).
# Every wait is bounded: the whole run has SLURM_SMOKE_TIMEOUT seconds (default 900). The daemons
# also die with this script if it is killed outright (setpriv --pdeathsig KILL).
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
softbench=$(realpath "${1:-$here/build/bench/softbench}")
limit=${SLURM_SMOKE_TIMEOUT:-900}
deadline=$((SECONDS + limit))
for p in munged slurmctld slurmd sbatch squeue scontrol sinfo scancel setpriv python3; do
  if ! command -v "$p" >/dev/null 2>&1; then
    echo "SKIP: $p not found (apt-get install slurm-wlm munge; scripts/install-deps.sh --tests installs them)"
    exit 77
  fi
done
[ -x "$softbench" ] || { echo "slurm-smoke: no softbench binary at $softbench" >&2; exit 1; }
work=${2:-$(mktemp -d /tmp/slurm-smoke.XXXXXX)}
rm -rf "$work" && mkdir -p "$work" && chmod 700 "$work"
pids=()
jobs_submitted=()
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [ ${#jobs_submitted[@]} -gt 0 ]; then timeout 20 scancel "${jobs_submitted[@]}" 2>/dev/null; fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' INT TERM
# Runs a daemon in the foreground of a background job that dies with this script.
daemon() { setpriv --pdeathsig KILL "$@" & pids+=($!); }
fail() {
  echo "slurm-smoke: FAIL: $*" >&2
  for f in "$work"/log/*.log "$work"/jobs/*.out; do [ -f "$f" ] && { echo "--- $f"; tail -n 25 "$f"; } >&2; done
  exit 1
}
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
# Waits until "$@" succeeds, at most until the deadline.
wait_for() {
  local what=$1; shift
  until "$@" >/dev/null 2>&1; do
    (( SECONDS > deadline )) && fail "timed out (SLURM_SMOKE_TIMEOUT=${limit} s) waiting for $what"
    sleep 1
  done
}

mkdir -p "$work"/{munge,state,spool,log,jobs,out}
# munge: a private key and socket (never the system's).
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
sock="$work/munge/munge.socket"
daemon munged --foreground --force --key-file="$work/munge/munge.key" --socket="$sock" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" --log-file="$work/log/munged.log" \
  > "$work/log/munged.stdout" 2>&1
wait_for "munged" test -S "$sock"

cpus=$(nproc)
cat > "$work/slurm.conf" <<CONF
ClusterName=softbench-smoke
SlurmctldHost=localhost
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
NodeName=localhost CPUs=$cpus State=UNKNOWN
PartitionName=smoke Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
daemon slurmctld -D -i -f "$SLURM_CONF" > "$work/log/slurmctld.stdout" 2>&1
daemon slurmd -D -N localhost -f "$SLURM_CONF" > "$work/log/slurmd.stdout" 2>&1
idle() { timeout 10 sinfo -h -n localhost -o %t | grep -Eq '^(idle|mix|alloc)'; }
wait_for "the node to become idle" idle
echo "slurm-smoke: private Slurm up in $work ($cpus CPUs, daemons ${pids[*]})"

# The shipped array script, two shards of the smoke sweep, then the merge after both.
export SWEEP=smoke OUT="$work/out/smoke" SOFTBENCH="$softbench"
cd "$here" || fail "cd $here"
array=$(timeout 60 sbatch --parsable --array=1-2 --cpus-per-task=1 --time=00:30:00 \
        --output="$work/jobs/array-%A_%a.out" scripts/slurm/sweep-array.sbatch) || fail "sbatch of the array script"
jobs_submitted+=("$array")
merge=$(timeout 60 sbatch --parsable --dependency="afterok:$array" --time=00:10:00 \
        --output="$work/jobs/merge-%j.out" scripts/slurm/sweep-merge.sbatch) || fail "sbatch of the merge script"
jobs_submitted+=("$merge")
echo "slurm-smoke: array job $array (2 shards), merge job $merge (afterok)"
# The suite template: two shards of a 3-episode suite into one folder, then the final --resume job.
suite_out="$work/out/suite"
sarray=$(SUITE="$here/tests/bench/suite_kill.yaml" OUT="$suite_out" SUITE_ARGS="--no-figures --no-plots" \
         timeout 60 sbatch --parsable --array=1-2 --cpus-per-task=1 --time=00:30:00 \
         --output="$work/jobs/suite-%A_%a.out" scripts/slurm/suite-array.sbatch) || fail "sbatch of the suite array"
jobs_submitted+=("$sarray")
sfinal=$(SUITE="$here/tests/bench/suite_kill.yaml" OUT="$suite_out" SUITE_ARGS="--no-figures --no-plots" \
         timeout 60 sbatch --parsable --dependency="afterok:$sarray" --export=ALL,FINAL=1 --time=00:10:00 \
         --output="$work/jobs/suite-final-%j.out" scripts/slurm/suite-array.sbatch) || fail "sbatch of the final suite job"
jobs_submitted+=("$sfinal")
echo "slurm-smoke: suite array job $sarray (2 shards), final job $sfinal (afterok)"
# Meanwhile, the unsharded reference outside Slurm.
# (In the background: a trapped signal interrupts `wait` at once, not after the sweep.)
GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0 timeout $((deadline - SECONDS)) "$softbench" sweep smoke --jobs 1 \
  --no-plots --out "$work/out/ref" > "$work/log/ref.log" 2>&1 &
wait $! || fail "unsharded reference sweep (see $work/log/ref.log)"
gone() { [ -z "$(timeout 10 squeue -h -j "$array,$merge,$sarray,$sfinal" -o %i 2>/dev/null)" ]; }
wait_for "jobs $array, $merge, $sarray and $sfinal to leave the queue" gone
state=$(timeout 10 scontrol show job "$merge" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1)
[ "$state" = "JobState=COMPLETED" ] || fail "merge job $merge: $state (expected COMPLETED)"
for i in 1 2; do
  [ -f "$OUT/shard-$i/sweep.csv" ] || fail "shard $i wrote no sweep.csv"
done
# The timing columns are the last four of sweep.csv.
untimed() { sed -E 's/(,[^,]*){4}$//' "$1"; }
[ -f "$OUT/all/sweep.csv" ] || fail "the merge wrote no $OUT/all/sweep.csv"
rows=$(($(wc -l < "$OUT/all/sweep.csv") - 1))
[ "$rows" -eq 4 ] || fail "merged table has $rows cells, expected 4"
diff <(untimed "$OUT/all/sweep.csv") <(untimed "$work/out/ref/sweep.csv") > "$work/log/diff.txt" ||
  fail "merged sweep.csv differs from the unsharded run (timings aside): $(cat "$work/log/diff.txt")"
# Negative control: the shards really split the cells (neither holds the whole table).
for i in 1 2; do
  n=$(($(wc -l < "$OUT/shard-$i/sweep.csv") - 1))
  [ "$n" -lt 4 ] && [ "$n" -gt 0 ] || fail "shard $i holds $n of 4 cells"
done
[ -f "$OUT/all/report.html" ] || fail "the merge wrote no report.html"
state=$(timeout 10 scontrol show job "$sfinal" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1)
[ "$state" = "JobState=COMPLETED" ] || fail "final suite job $sfinal: $state (expected COMPLETED)"
python3 - "$suite_out/summary.json" <<'PY' || fail "suite table after the shards and the final job"
import json, sys
j = json.load(open(sys.argv[1]))
ok = j["complete"] and j["episodes_planned"] == 3 and j["episodes_finished"] == 3 and j["gates"]["passed"]
print(f"suite: {j['episodes_finished']} of {j['episodes_planned']} episodes, resumed {j['episodes_resumed']}, "
      f"complete {j['complete']}, gates passed {j['gates']['passed']}")
sys.exit(0 if ok and j["episodes_resumed"] == 3 else 1)
PY
echo "slurm-smoke: ok: 2 array tasks + afterok merge gave all 4 cells, equal to the unsharded run's table;"
echo "slurm-smoke: ok: 2 suite shards + the final --resume job gave the complete suite table"
