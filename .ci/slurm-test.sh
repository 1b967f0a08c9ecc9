#!/usr/bin/env bash
# A real one-node Slurm cluster on this host, and the study run on it as a job array.
#
# 1. Installs munge and slurm-wlm from Debian when missing (needs root, as CI is).
# 2. Writes a one-node slurm.conf (CPUs=2, proctrack/linuxproc, task/none, select/cons_tres;
#    state, spool, logs, munge key and socket in a temporary directory), starts munged,
#    slurmctld and slurmd, and stops every daemon it started, by its pid file, whatever the
#    outcome (trap).
# 3. Array test: `repro slurm --submit` of configs/reduced.toml in 4 shards (a prepare job, the
#    array, an assembly job, chained by afterok); waits for the
#    assembly job (bounded); results/ and figures/ must be byte-identical to a plain local
#    `repro run all` of the same design into another cache (every Parquet, PNG and REPORT.md;
#    manifest.json is compared with the run directory
#    removed from the recorded figure paths).
# 4. Interrupted shard: a heavier design (configs/reduced.toml with more replicates), `scancel`
#    of array task 1 mid-run, then `repro slurm --tasks 1 --submit`; the results must again be
#    byte-identical to a local run, and no case computed twice (counted from the jobs' output).
#
# Uses the release binary that `cargo test --release --workspace` built (target/release/repro, honouring
# CARGO_TARGET_DIR). SLURM_TEST_KEEP=1 keeps the temporary directory.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/repro"
case "$BIN" in /*) ;; *) BIN="$ROOT/$BIN" ;; esac
START=$(date +%s)
say() { echo "slurm-test: $*"; }
die() { echo "slurm-test: FAILED: $*" >&2; exit 1; }
[ -x "$BIN" ] || die "$BIN not found (run cargo test --release --locked first)"

# ---- 1. packages
missing=()
command -v munged >/dev/null 2>&1 || [ -x /usr/sbin/munged ] || missing+=(munge)
for c in slurmctld slurmd sbatch squeue scontrol scancel; do
    command -v "$c" >/dev/null 2>&1 || [ -x "/usr/sbin/$c" ] || { missing+=(slurm-wlm); break; }
done
if [ ${#missing[@]} -gt 0 ]; then
    [ "$(id -u)" = 0 ] || die "${missing[*]} missing and not root: apt-get install ${missing[*]}"
    say "installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
export PATH="$PATH:/usr/sbin:/sbin"

# ---- 2. a one-node cluster in a temporary directory
T=$(mktemp -d /tmp/repro-slurm.XXXXXX)
chmod 700 "$T"
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/log"
chmod 700 "$T/munge"
PIDFILES=()
cleanup() {
    local rc=$?
    set +e
    if [ -f "${SLURM_CONF:-/nonexistent}" ] && [ -f "$T/slurmctld.pid" ]; then
        # Jobs first (their steps are children of slurmd), bounded.
        squeue -h -o %A 2>/dev/null | sort -u | xargs -r scancel 2>/dev/null
        for _ in $(seq 40); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.25; done
    fi
    local i pid
    for ((i = ${#PIDFILES[@]} - 1; i >= 0; i--)); do
        [ -f "${PIDFILES[$i]}" ] || continue
        pid=$(cat "${PIDFILES[$i]}" 2>/dev/null)
        [ -n "$pid" ] || continue
        kill "$pid" 2>/dev/null
        for _ in $(seq 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
        kill -0 "$pid" 2>/dev/null && { echo "slurm-test: $(basename "${PIDFILES[$i]}" .pid) ($pid) ignored TERM; KILL" >&2; kill -KILL "$pid" 2>/dev/null; }
    done
    if [ $rc -ne 0 ]; then
        for f in "$T"/log/*.log; do [ -f "$f" ] && { echo "--- $f (tail)" >&2; tail -n 25 "$f" >&2; }; done
        for f in "$T"/*/slurm/*.out; do [ -f "$f" ] && { echo "--- $f" >&2; tail -n 15 "$f" >&2; }; done
    fi
    if [ "${SLURM_TEST_KEEP:-0}" = 1 ]; then echo "slurm-test: kept $T" >&2; else rm -rf "$T"; fi
    exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

free_port() {
    local p
    for _ in $(seq 50); do
        p=$((20000 + RANDOM % 30000))
        (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
    done
    die "no free port"
}
NODE=$(hostname -s)
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
[ "$CTLD_PORT" != "$SLURMD_PORT" ] || SLURMD_PORT=$((CTLD_PORT + 1))

dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
PIDFILES+=("$T/munge/munged.pid")
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.socket" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/log/munged.log" --seed-file="$T/munge/munged.seed" \
    || die "munged did not start"

export SLURM_CONF="$T/slurm.conf"
cat > "$SLURM_CONF" <<EOF
ClusterName=repro-test
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=sched_min_interval=0
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
MinJobAge=600
KillWait=5
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
PIDFILES+=("$T/slurmctld.pid")
slurmctld -c || die "slurmctld did not start"
PIDFILES+=("$T/slurmd.pid")
slurmd -N "$NODE" || die "slurmd did not start"
for _ in $(seq 120); do
    sinfo -h -N -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break
    sleep 0.25
done
sinfo -h -N -o %t | grep -qE '^(idle|mix|alloc)' || die "node $NODE not idle: $(sinfo -N 2>&1)"
say "one-node cluster up on $NODE (ports $CTLD_PORT, $SLURMD_PORT; $(sbatch --version 2>&1 | head -1), $(munged --version 2>&1 | head -1)) $(( $(date +%s) - START )) s after the start"

# ---- helpers
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
state_of() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }
# wait_done JOB SECONDS: waits until JOB (every task of an array) has left the queue.
wait_done() {
    local deadline=$(( $(date +%s) + $2 ))
    while [ -n "$(squeue -h -j "$1" 2>/dev/null)" ]; do
        [ "$(date +%s)" -lt "$deadline" ] || die "job $1 still queued after $2 s: $(squeue -j "$1" 2>&1)"
        sleep 0.25
    done
}
# wait_final JOB SECONDS: a single job's final state.
wait_final() {
    local deadline=$(( $(date +%s) + $2 )) st
    while :; do
        st=$(state_of "$1")
        case "$st" in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED) echo "$st"; return;; esac
        [ "$(date +%s)" -lt "$deadline" ] || die "job $1 not done after $2 s (state $st): $(scontrol -o show job "$1" 2>&1 | grep -o 'Reason=[^ ]*')"
        sleep 0.25
    done
}
# local_run NAME CONFIG: a plain `repro run all` into $T/NAME.
local_run() {
    local t0; t0=$(now)
    "$BIN" --config "$2" --cache-dir "$T/$1/cache" --results-dir "$T/$1/results" --figures-dir "$T/$1/figures" --jobs 2 run all > "$T/$1.log" \
        || { cat "$T/$1.log"; die "local run $1 failed"; }
    LOCAL_S=$(since "$t0")
}
# compare A B: every published file byte for byte; manifest.json up to the run directory.
compare() {
    local a="$T/$1" b="$T/$2" n=0 f
    (cd "$a" && find results figures -type f | sort) > "$T/files-$1"
    (cd "$b" && find results figures -type f | sort) > "$T/files-$2"
    diff "$T/files-$1" "$T/files-$2" >&2 || die "$1 and $2 published different files"
    while read -r f; do
        if [ "$(basename "$f")" = manifest.json ]; then
            # Figures outside the results directory are recorded by their absolute path.
            cmp -s <(sed -e "s|$a/||g" "$a/$f") <(sed -e "s|$b/||g" "$b/$f") \
                || die "$f differs beyond the run directory"
        else
            cmp "$a/$f" "$b/$f" || die "$f differs between $1 and $2"
        fi
        n=$((n + 1))
    done < "$T/files-$1"
    say "$1 = $2: $n files byte-identical ($(grep -c '\.parquet$' "$T/files-$1") Parquet, $(grep -c '\.png$' "$T/files-$1") PNG, REPORT.md; manifest.json up to the run directory)"
}
# counts LOG: "computed cached in_shard total" from a shard's coupled line.
counts() {
    grep -E '^coupled +shard ' "$1" | sed -E 's/.*\(([0-9]+) cases computed, ([0-9]+) cached, of ([0-9]+) in this shard and ([0-9]+) in all.*/\1 \2 \3 \4/'
}
# submit NAME CONFIG [ARGS...]: `repro slurm --submit`, sets SHARDS_JOB and ASSEMBLY_JOB.
submit() {
    local name=$1 cfg=$2; shift 2
    "$BIN" --config "$cfg" --cache-dir "$T/$name/cache" --results-dir "$T/$name/results" --figures-dir "$T/$name/figures" \
        slurm --out "$T/$name/slurm" --time 00:10:00 "$@" --submit > "$T/submit.out" || { cat "$T/submit.out"; die "repro slurm --submit failed"; }
    cat "$T/submit.out"
    SHARDS_JOB=$(grep -o 'shards_job=[0-9]*' "$T/submit.out" | cut -d= -f2)
    ASSEMBLY_JOB=$(grep -o 'assembly_job=[0-9]*' "$T/submit.out" | cut -d= -f2)
    [ -n "$SHARDS_JOB" ] && [ -n "$ASSEMBLY_JOB" ] || die "no job ids from repro slurm"
}

# ---- 3. the reduced design as a 4-task array
CFG="$ROOT/configs/reduced.toml"
t0=$(now)
submit array "$CFG" --shards 4 --cpus-per-task 1
st=$(wait_final "$ASSEMBLY_JOB" 180)
ARRAY_S=$(since "$t0")
[ "$st" = COMPLETED ] || die "assembly job $ASSEMBLY_JOB ended $st"
total=0
for k in 1 2 3 4; do
    log=$(ls "$T"/array/slurm/shard-"${SHARDS_JOB}"_"$k".out)
    read -r c cached mine all < <(counts "$log")
    say "array task $k: $c cases computed, $cached cached, of $mine in its shard ($all in all)"
    [ "$cached" = 0 ] || die "task $k found $cached cases cached in a fresh cache"
    grep -qE '^modes +fresh' "$log" && grep -qE '^profiles +fresh' "$log" || die "task $k did not find modes and profiles prepared"
    total=$((total + c))
done
[ "$total" = "$all" ] || die "the shards computed $total cases, the design has $all"
grep -qE "^coupled .*\(0 of $all cases computed, $all cached\)" "$T"/array/slurm/assemble-"$ASSEMBLY_JOB".out \
    || die "the assembly job computed cases: $(grep '^coupled' "$T"/array/slurm/assemble-"$ASSEMBLY_JOB".out)"
grep -q "formula checks: .* 0 failed" "$T"/array/slurm/assemble-"$ASSEMBLY_JOB".out || die "verify in the assembly job"
local_run local "$CFG"
say "4-shard array: ${ARRAY_S} s from submission to the assembly job's end; local run all of the same design: ${LOCAL_S} s"
compare array local

# ---- 4. an interrupted shard: scancel mid-run, resubmit, nothing computed twice
HEAVY="$T/heavy.toml"
REPS=100
sed -E "s/^replicates = [0-9]+/replicates = $REPS/; s|^base = \"\.\./pipeline\.toml\"|base = \"$ROOT/pipeline.toml\"|" "$CFG" > "$HEAVY"
grep -q "^base = \"$ROOT/pipeline.toml\"" "$HEAVY" && grep -q "^replicates = $REPS" "$HEAVY" || die "could not write $HEAVY from $CFG"
t0=$(now)
submit heavy "$HEAVY" --shards 4 --cpus-per-task 1
# Tasks 1 and 2 run first (one CPU each); cancel task 1 once about a quarter of its shard is done
# (both running tasks add cases at about the same rate).
in_shard=$(( 2 * 2 * 2 * 2 * REPS / 4 ))
deadline=$(( $(date +%s) + 120 ))
while :; do
    n=$( { find "$T/heavy/cache/cases/coupled" -name '*.json' ! -name '.tmp*' 2>/dev/null || true; } | wc -l)
    [ "$n" -ge $((in_shard / 2)) ] && break
    st=$(state_of "${SHARDS_JOB}_1")
    case "$st" in ""|PENDING|CONFIGURING|RUNNING) ;; *) die "task 1 ended ($st) before it could be cancelled";; esac
    [ "$(date +%s)" -lt "$deadline" ] || die "no progress in the heavy shards"
    sleep 0.1
done
scancel "${SHARDS_JOB}_1"
say "cancelled array task ${SHARDS_JOB}_1 with $n case files in the cache"
wait_done "$SHARDS_JOB" 240
c1=$(state_of "${SHARDS_JOB}_1")
[ "$c1" = CANCELLED ] || die "task 1 ended $c1, not CANCELLED"
# Its assembly job can never start (afterok): cancel it, resubmit task 1 with a new one.
scancel "$ASSEMBLY_JOB"
first_s=$(since "$t0")
submit heavy "$HEAVY" --shards 4 --cpus-per-task 2 --tasks 1
st=$(wait_final "$ASSEMBLY_JOB" 180)
HEAVY_S=$(since "$t0")
[ "$st" = COMPLETED ] || die "assembly job $ASSEMBLY_JOB after the resubmission ended $st"
computed=0
for k in 2 3 4; do
    read -r c cached mine all < <(counts "$(ls "$T"/heavy/slurm/shard-*_"$k".out | head -1)")
    say "heavy task $k: $c computed, $cached cached, of $mine"
    [ "$cached" = 0 ] && [ "$c" = "$mine" ] || die "heavy task $k recomputed or skipped cases"
    computed=$((computed + c))
done
read -r c cached mine all < <(counts "$T"/heavy/slurm/shard-"${SHARDS_JOB}"_1.out)
say "resubmitted task 1: $c computed, $cached cached (finished by the cancelled run), of $mine"
[ "$cached" -gt 0 ] && [ "$cached" -lt "$mine" ] || die "the cancelled task had finished $cached of $mine: not cancelled mid-run"
[ $((c + cached)) = "$mine" ] || die "task 1: $c + $cached != $mine"
computed=$((computed + c + cached))
[ "$computed" = "$all" ] || die "cases computed once each: $computed, design: $all"
grep -qE "^coupled .*\(0 of $all cases computed, $all cached\)" "$T"/heavy/slurm/assemble-"$ASSEMBLY_JOB".out || die "the second assembly computed cases"
leftover=$(find "$T/heavy/cache" -name '.tmp-*' | wc -l)
say "scancel test: every case computed exactly once ($computed of $all, $cached of them by the cancelled task); $leftover temporary file(s) left by the cancelled writer, none visible as an entry"
local_run heavy-local "$HEAVY"
say "heavy design: cluster ${HEAVY_S} s (cancel after ${first_s} s included); local run all ${LOCAL_S} s"
compare heavy heavy-local
say "passed in $(( $(date +%s) - START )) s"
