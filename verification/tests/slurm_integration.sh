#!/bin/bash
# A campaign through a real one-node Slurm (docs/executors.md § The integration test).
#   slurm_integration.sh JAMSCALE_SIM JAMSCALE_VERIFY
# Starts munged (a key of its own) and slurmctld + slurmd (a slurm.conf of its own, in a temp dir,
# on ports of its own), runs a 3-point overdamped-soft campaign with --executor slurm, cancels one
# array task before it runs (the job is submitted held), checks that --collect names the missing
# point, re-submits and checks that only that point ran again, then runs the same campaign with
# --executor local into another runs dir and checks that the report rows (measured, error,
# verdict) are identical. Every daemon it started is stopped on exit (trap), failure included.
# Exit 0 passed, 1 failed, 77 skipped: the daemons cannot start here (the reason is printed).
set -euo pipefail

sim=$(realpath "$1")
verify=$(realpath "$2")
start_s=$(date +%s.%N)

skip() {
  echo "SKIP: $*"
  exit 77
}
fail() {
  echo "FAIL: $*"
  exit 1
}

for c in munged slurmctld slurmd sbatch squeue scancel scontrol sinfo python3; do
  command -v "$c" > /dev/null || skip "$c is not installed (Debian 12 packages slurm-wlm, munge, python3)"
done
[ "$(id -u)" -eq 0 ] || skip "not root: this one-node Slurm runs slurmd as SlurmUser=root"

t=$(mktemp -d /tmp/jamscale-slurm.XXXXXX)
chmod 755 "$t"
export SLURM_CONF=$t/slurm.conf

cleanup() {
  set +e
  [ -f "$t/slurmctld.pid" ] && scancel --quiet --user=root > /dev/null 2>&1
  local f pid i
  for f in slurmd slurmctld munged; do
    [ -f "$t/$f.pid" ] || continue
    pid=$(cat "$t/$f.pid")
    kill "$pid" 2> /dev/null
    for i in $(seq 1 50); do
      kill -0 "$pid" 2> /dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2> /dev/null
  done
  if [ "${JAMSCALE_KEEP_SLURM_TEST:-}" = 1 ]; then echo "kept $t"; else rm -rf "$t"; fi
}
trap cleanup EXIT

logs() { tail -n 5 "$t"/log/*.log 2> /dev/null | sed 's/^/    /'; }

# --- munge: a key of its own, a socket of its own.
mkdir -p "$t/munge" "$t/log" "$t/state" "$t/spool"
chmod 700 "$t/munge"
head -c 1024 /dev/urandom > "$t/munge/munge.key"
chmod 400 "$t/munge/munge.key"
munged --key-file="$t/munge/munge.key" --socket="$t/munge/socket" --pid-file="$t/munged.pid" \
  --log-file="$t/log/munged.log" --seed-file="$t/munge/seed" --force > "$t/log/munged.out" 2>&1 ||
  skip "munged did not start: $(cat "$t/log/munged.out")"
for i in $(seq 1 50); do [ -S "$t/munge/socket" ] && break; sleep 0.1; done
munge -S "$t/munge/socket" -n > /dev/null 2>&1 || skip "munged does not answer on $t/munge/socket: $(logs)"

# --- slurm.conf: one node (this machine), no cgroups, no accounting, state in $t.
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
port=$((20000 + ($$ % 20000)))
cat > "$SLURM_CONF" << EOF
ClusterName=jamscaletest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$t/munge/socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=30
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/log/slurmctld.log
SlurmdLogFile=$t/log/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=jamscale Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF" > "$t/log/slurmctld.out" 2>&1 || skip "slurmctld did not start: $(cat "$t/log/slurmctld.out") $(logs)"
slurmd -f "$SLURM_CONF" > "$t/log/slurmd.out" 2>&1 || skip "slurmd did not start: $(cat "$t/log/slurmd.out") $(logs)"
idle=0
for i in $(seq 1 100); do
  if sinfo -h -o %T 2> /dev/null | grep -q idle; then idle=1; break; fi
  sleep 0.2
done
[ $idle = 1 ] || skip "the node never became idle in 20 s: $(sinfo 2>&1) $(logs)"
echo "slurm up on $host (ports $port, $((port + 1))) after $(python3 -c "import time; print(round(time.time() - $start_s, 1))") s"

# --- the campaign: 3 points of overdamped-soft, 2D, N = 64, a few seconds each.
claims=$t/claims.toml
cat > "$claims" << 'EOF'
[[campaign]]
id = "tiny-soft"
description = "overdamped-soft, 2D, N = 64, p/k = 1e-3: three viscous numbers, short runs (the Slurm integration test)"

[campaign.quick]
scene = """
[system]
dimension = 2
particles = 64
seed = 1
[model]
engine = "overdamped-soft"
stiffness = 1.0
drag = 1.0
[drive]
control = "pressure"
pressure = 1e-3
viscous_number = {J}
strain = {strain}
transient = 0.1
[measure]
every = {every}
observables = ["stress", "coordination", "power"]
"""
points = [
  { id = "J4e-2", J = 4e-2, strain = 0.6, every = 4e-3 },
  { id = "J2e-2", J = 2e-2, strain = 0.6, every = 2e-3 },
  { id = "J1e-2", J = 1e-2, strain = 0.6, every = 1e-3 },
]

[[claim]]
id = "tiny.power_identity_soft"
kind = "check"
relation = "injected power = dissipated power + dE/dt"
paper_ref = "Eq. (1)"
predicts = []
literature = ""
needs = "the overdamped-soft engine"

[claim.check]
expected = 1.0
tolerance = 0.5
reason = "short runs of N = 64: the elastic energy's rate does not average out; the test compares executors, not physics"

[claim.quick]
campaign = "tiny-soft"
points = ["J4e-2", "J2e-2", "J1e-2"]
x = "power_dissipated"
y = "power_injected"
model = "ratio"
measure = "exponent"
note = "the ratio of the run means at each point"
EOF
common=(--claims "$claims" --tier quick --sim "$sim" --envelopes "$t/no-envelopes.toml" --only tiny.power_identity_soft)
root=$t/runs-slurm/quick/tiny-soft

# 1. Submitted held, task 1 (J2e-2) cancelled before it runs, then released.
set +e
"$verify" "${common[@]}" --runs "$t/runs-slurm" --out "$t/report-0" --executor slurm --no-wait \
  --sbatch-arg=--hold > "$t/verify-0.log" 2>&1
rc=$?
set -e
[ $rc = 77 ] || fail "--no-wait: exit $rc (expected 77, the claim not run yet): $(cat "$t/verify-0.log")"
job=$(cat "$root/slurm-job")
grep -q '^#SBATCH --array=0-2$' "$root/slurm-array.sh" || fail "the first array has not 3 tasks: $(cat "$root/slurm-array.sh")"
scancel "${job}_1"
scontrol release "$job"
for i in $(seq 1 300); do
  [ -z "$(squeue -h -j "$job" -o %i 2> /dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -j "$job" -o %i 2> /dev/null)" ] || fail "job $job still queued after 60 s: $(squeue)"
[ -f "$root/J4e-2/summary.json" ] && [ -f "$root/J1e-2/summary.json" ] || fail "tasks 0 and 2 left no summary: $(ls -R "$root") $(cat "$root"/*.log)"
[ ! -e "$root/J2e-2/summary.json" ] || fail "the cancelled task 1 ran"

# 2. --collect: the claim is not-run and names the missing point; nothing is run or written.
before=$(find "$t/runs-slurm" -printf '%p %s %T@\n' | sort | md5sum)
set +e
"$verify" "${common[@]}" --runs "$t/runs-slurm" --out "$t/report-collect" --collect > "$t/verify-collect.log" 2>&1
rc=$?
set -e
[ $rc = 77 ] || fail "--collect: exit $rc (expected 77: the claim not run): $(cat "$t/verify-collect.log")"
[ "$before" = "$(find "$t/runs-slurm" -printf '%p %s %T@\n' | sort | md5sum)" ] || fail "--collect changed the runs dir"
python3 - "$t/report-collect/claim-tiny.power_identity_soft.json" << 'EOF' || fail "--collect's row"
import json, sys
row = json.load(open(sys.argv[1]))["claims"][0]
assert row["verdict"] == "not-run", row
assert row["missing_points"] == ["J2e-2"], row
assert "J2e-2" in row["reason"] and "--collect" in row["reason"], row["reason"]
print("collect row:", row["reason"])
EOF

# 3. Re-submission: only J2e-2 runs; the other two summaries are untouched.
kept=$(md5sum "$root/J4e-2/summary.json" "$root/J1e-2/summary.json")
"$verify" "${common[@]}" --runs "$t/runs-slurm" --out "$t/report-slurm" --executor slurm --slurm-poll 0.5 \
  > "$t/verify-slurm.log" 2>&1 || fail "--executor slurm, re-submitted: exit $?: $(cat "$t/verify-slurm.log")"
grep -q '^#SBATCH --array=0-0$' "$root/slurm-array.sh" || fail "the re-submission is not one task: $(cat "$root/slurm-array.sh")"
grep -q "^  0) point='J2e-2';" "$root/slurm-array.sh" || fail "the re-submission is not J2e-2: $(cat "$root/slurm-array.sh")"
[ "$kept" = "$(md5sum "$root/J4e-2/summary.json" "$root/J1e-2/summary.json")" ] || fail "a finished point ran again"
python3 - "$root" "$host" << 'EOF' || fail "provenance"
import json, socket, sys
root = sys.argv[1]
for p in ["J4e-2", "J2e-2", "J1e-2"]:
    g = json.load(open(f"{root}/{p}/summary.json"))["generated_by"]
    h = 0xcbf29ce484222325
    for b in open(f"{root}/{p}.toml", "rb").read():
        h = ((h ^ b) * 0x100000001b3) % 2**64
    assert g["executor"] == "slurm", g
    assert g["host"] == socket.gethostname(), g
    assert g["scene_hash"] == f"{h:016x}", (g, f"{h:016x}")
print("provenance: executor slurm, host, scene_hash (FNV-1a 64 of the scene file) on all 3 points")
EOF

# 4. The same campaign with the local executor: the same rows.
"$verify" "${common[@]}" --runs "$t/runs-local" --out "$t/report-local" > "$t/verify-local.log" 2>&1 ||
  fail "--executor local: exit $?: $(cat "$t/verify-local.log")"
python3 - "$t/report-slurm/claim-tiny.power_identity_soft.json" "$t/report-local/claim-tiny.power_identity_soft.json" \
  "$t/runs-local/quick/tiny-soft/J1e-2/summary.json" << 'EOF' || fail "slurm and local reports differ"
import json, sys
slurm, local = (json.load(open(f))["claims"] for f in sys.argv[1:3])
assert json.load(open(sys.argv[3]))["generated_by"]["executor"] == "local"
keys = ["id", "measured", "error", "verdict", "check_values"]
assert len(slurm) == len(local) == 1
for a, b in zip(slurm, local):
    assert isinstance(a["measured"], (int, float)), a  # a number, so the comparison is not vacuous
    assert len(a["check_values"]) == 3, a
    for k in keys:
        assert a.get(k) == b.get(k), (k, a.get(k), b.get(k))
    # Each point's run means and errors too (not its runtime, reuse flag or commit).
    same = lambda p: {k: v for k, v in p.items() if k not in ("reused", "runtime_s", "sim_commit")}
    assert [same(p) for p in a["points"]] == [same(p) for p in b["points"]], (a["points"], b["points"])
    print("rows equal:", {k: a.get(k) for k in keys[:4]}, "and the 3 points' values and errors")
EOF
echo "PASS: slurm campaign, resubmission of the cancelled point, --collect, equal to local," \
  "in $(python3 -c "import time; print(round(time.time() - $start_s, 1))") s"
