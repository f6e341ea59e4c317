#!/usr/bin/env bash
# A one-node Slurm cluster on localhost (munged, slurmctld, slurmd, each with its own configuration,
# socket, ports and state under a scratch folder), a 2-rank `symdock-mpi montecarlo` job cancelled
# mid-run with scancel, resumed with --resume under srun, and compared with the single-process
# campaign: runs.csv row for row apart from compute_time, summary.json byte for byte, no journal left.
# Skips (exit 77, the reason on stdout) when Slurm or munge is not installed, when not root, or when
# the cluster does not come up. Usage: resume.sh SYMDOCK SYMDOCK_MPI PROBLEM_FILE
set -euo pipefail
symdock=$1 symdock_mpi=$2 problem=$3
runs=${SYMDOCK_SLURM_RUNS:-3000} seed=7

skip() { echo "SKIP: $*"; exit 77; }
for c in munged slurmctld slurmd srun sbatch scancel sinfo squeue; do
  command -v "$c" >/dev/null || skip "$c not installed (Debian: munge slurmctld slurmd slurm-client)"
done
[ "$(id -u)" -eq 0 ] || skip "not root: slurmd and munged must be started as root"
id munge >/dev/null 2>&1 || skip "no munge user"
[ -x "$symdock_mpi" ] || skip "symdock-mpi not built"

# Under the sanitizers the ranks keep ASan and UBSan but not LeakSanitizer (OpenMPI's own leaks at
# MPI_Finalize: tests/test_mpi.cpp).
if [ -n "${ASAN_OPTIONS:-}" ]; then export ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0"; fi

work=$(mktemp -d /tmp/symdock_slurm.XXXXXX)
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT
chmod 755 "$work"
host=$(hostname -s)
cpus=$(nproc)
port=$((17000 + RANDOM % 2000))

# munge: its own key, socket and files (munged refuses keys and folders others can write).
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$work/munge"
chmod 755 "$work/munge"
chmod 400 "$work/munge/munge.key"
setpriv --reuid=munge --regid=munge --init-groups munged -F --key-file="$work/munge/munge.key" --socket="$work/munge/munge.sock" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed" \
  >"$work/munge/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$work/munge/munge.sock" ] && break; sleep 0.1; done
[ -S "$work/munge/munge.sock" ] || skip "munged did not start: $(tail -n 1 "$work/munge/munged.out" 2>/dev/null)"

mkdir -p "$work/state" "$work/spool" "$work/log"
cat >"$work/slurm.conf" <<CONF
ClusterName=symdocktest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/munge.sock
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
KillWait=5
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -i -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
pids+=($!)
up=
for _ in $(seq 60); do
  if [ "$(timeout 5 sinfo -h -o %t 2>/dev/null)" = idle ]; then up=1; break; fi
  sleep 0.2
done
[ -n "$up" ] || skip "the one-node cluster did not come up: $(tail -n 3 "$work/log/slurmctld.log" "$work/log/slurmd.log" 2>/dev/null | tr '\n' ' ')"
srun --mpi=list 2>&1 | grep -q pmix || skip "srun offers no pmix"
echo "slurm: one-node cluster $host ($cpus CPUs) up on port $port"

# The single-process campaign.
"$symdock" montecarlo "$problem" --runs "$runs" --seed "$seed" --out "$work/ref" 2>"$work/ref.err" >/dev/null

# The 2-rank job, cancelled once both ranks have journaled runs.
out=$work/mc
jobid=$(sbatch --parsable --ntasks=2 --requeue --open-mode=append -o "$work/job.log" -e "$work/job.log" \
  --wrap "srun --mpi=pmix '$symdock_mpi' montecarlo '$problem' --runs $runs --seed $seed --resume '$out' --progress-interval 0")
count() { cat "$out"/.journal/rank-*.csv 2>/dev/null | wc -l; }
ranks_journaled() { ls "$out"/.journal/rank-*.csv 2>/dev/null | wc -l; }
for _ in $(seq 600); do
  [ "$(ranks_journaled)" -ge 2 ] && [ "$(count)" -ge 200 ] && break
  sleep 0.1
done
[ "$(ranks_journaled)" -ge 2 ] || { cat "$work/job.log"; echo "FAIL: the job journaled no runs on 2 ranks"; exit 1; }
scancel --signal=KILL --full "$jobid"
for _ in $(seq 300); do [ -z "$(squeue -h -j "$jobid" 2>/dev/null)" ] && break; sleep 0.1; done
journaled=$(( $(count) - 2 ))
echo "slurm: job $jobid cancelled with $journaled of $runs runs journaled"
[ "$journaled" -lt "$runs" ] || { echo "FAIL: the job finished before scancel (raise SYMDOCK_SLURM_RUNS)"; exit 1; }
# Slurm delivers the cancel to the step's tasks as it sees fit (SIGTERM first, or SIGKILL): the ranks
# leave either the files of an interrupted campaign or none, and the journal either way.
if [ -e "$out/runs.csv" ]; then
  grep -q '"status": "interrupted"' "$out/summary.json" || { echo "FAIL: the cancelled job wrote a completed campaign"; exit 1; }
fi

# Resumed in the same folder by a new 2-rank step.
srun --mpi=pmix -n 2 "$symdock_mpi" montecarlo "$problem" --runs "$runs" --seed "$seed" --resume "$out" 2>"$work/resume.err" >/dev/null \
  || { cat "$work/resume.err"; echo "FAIL: the resumed job failed"; exit 1; }
grep -q "resumed from the journal" "$work/resume.err" || { cat "$work/resume.err"; echo "FAIL: nothing resumed"; exit 1; }
[ ! -e "$out/.journal" ] || { echo "FAIL: the journal is left after the campaign"; exit 1; }
drop_time() { sed 's/,[^,]*$//' "$1"; }
if ! cmp -s <(drop_time "$out/runs.csv") <(drop_time "$work/ref/runs.csv"); then
  diff <(drop_time "$out/runs.csv") <(drop_time "$work/ref/runs.csv") | head -5
  echo "FAIL: runs.csv differs from the single-process campaign's"
  exit 1
fi
cmp "$out/summary.json" "$work/ref/summary.json" || { echo "FAIL: summary.json differs"; exit 1; }
echo "slurm: resumed 2-rank campaign ($journaled runs from the journal) equals the single-process one: $((runs)) rows"
