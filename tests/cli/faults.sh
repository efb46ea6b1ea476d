#!/usr/bin/env bash
# Fault injection: SIGKILL at random moments of relax, startup, quasistatic and an ensemble; a
# file-size limit hit while writing; corrupted and truncated checkpoints. After every fault the
# output opens, and --resume or a rerun gives the uninterrupted result (resumed dynamics within
# RESUME_TOL of max|G_r|: the integrator restarts at first order there; reruns bit for bit).
# Usage: faults.sh JAMRHEO [KILLS_PER_PROTOCOL]   (label "faults"; about 3 minutes with 20)
set -u
J=$(realpath "$1")
kills=${2:-20}
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
cmp="$py $here/tests/cli/compare_runs.py"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
RESUME_TOL=1e-6
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
RANDOM=12345 # the kill times are the same in every run of this script
opens() { $py -c "import h5py, sys; h5py.File(sys.argv[1], 'r').attrs['schema']" "$1" 2>/dev/null; }

cd "$T"
"$J" prepare --N 64 --pressure 1e-3 --seed 2 -o p.h5 >/dev/null || bad "prepare"
relax=(relax p.h5 --gamma0 1e-3 --t-end 1e5 --checkpoint-interval 0.02)
startup=(startup p.h5 --gamma-dot 1e-4 --gamma-max 0.02 --checkpoint-interval 0.02)
quasi=(quasistatic p.h5 --schedule log --gamma-min 1e-6 --gamma-max 1e-2 --steps 100)

# timed CMD... : run CMD, set $run_ms to its wall time in milliseconds.
timed() {
  local t0
  t0=$(date +%s%N)
  "$@" >/dev/null 2>&1
  local rc=$?
  run_ms=$((($(date +%s%N) - t0) / 1000000))
  return $rc
}
# kill_at CMD... : start CMD, SIGKILL it at a random moment of its run ($run_ms); returns once
# it is gone.
kill_at() {
  "$@" >/dev/null 2>&1 &
  local pid=$! ms=$(((RANDOM * 32768 + RANDOM) % (run_ms + 1)))
  sleep "$((ms / 1000)).$(printf '%03d' $((ms % 1000)))"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

for proto in relax startup; do
  if [ $proto = relax ]; then cmd=("${relax[@]}"); ds=/relax/G_r; else cmd=("${startup[@]}"); ds=/startup/G_r; fi
  timed "$J" "${cmd[@]}" -o ref_$proto.h5 || bad "$proto reference run"
  resumed=0 rerun=0 worst=0
  for k in $(seq 1 "$kills"); do
    rm -f k.h5 k.h5.part
    kill_at "$J" "${cmd[@]}" -o k.h5
    if [ -e k.h5 ]; then
      opens k.h5 && ok || bad "$proto killed (trial $k): k.h5 does not open"
      if "$J" $proto --resume -o k.h5 >/dev/null 2>&1; then ok; else bad "$proto --resume after a kill (trial $k)"; fi
      out=$($cmp ref_$proto.h5 k.h5 $ds --tol $RESUME_TOL) && ok || bad "$proto resumed (trial $k): $out"
      resumed=$((resumed + 1))
      worst=$($py -c "import sys; print(max(float(sys.argv[1]), float(sys.argv[2].split()[-3])))" "$worst" "$out")
    else
      "$J" "${cmd[@]}" -o k.h5 >/dev/null && ok || bad "$proto rerun (trial $k)"
      out=$($cmp ref_$proto.h5 k.h5 $ds) && ok || bad "$proto rerun (trial $k) differs: $out"
      rerun=$((rerun + 1))
    fi
  done
  echo "$proto: $kills kills, $resumed resumed (largest difference $worst of max|G_r|), $rerun rerun from scratch"
done

timed "$J" "${quasi[@]}" -o ref_q.h5 || bad "quasistatic reference run"
partial=0
for k in $(seq 1 "$kills"); do
  rm -f q.h5 q.h5.part
  kill_at "$J" "${quasi[@]}" -o q.h5
  if [ -e q.h5 ]; then
    opens q.h5 && ok || bad "quasistatic killed (trial $k): q.h5 does not open"
    partial=$((partial + 1))
  fi
  "$J" "${quasi[@]}" -o q.h5 --overwrite >/dev/null && ok || bad "quasistatic rerun (trial $k)"
  out=$($cmp ref_q.h5 q.h5 /quasistatic/sigma_xy) && ok || bad "quasistatic rerun (trial $k) differs: $out"
done
echo "quasistatic: $kills kills, $partial left a partial file that opens; every rerun bit for bit"

# An ensemble killed outright (driver and workers) at random moments, rerun after each kill.
cat >study.toml <<'EOS'
[study]
packings = 4
N = [16, 32]
pressure = 1e-2
protocols = ["relax", "quasistatic"]
[relax]
t_end = 100
[quasistatic]
steps = 20
EOS
timed "$J" ensemble study.toml -o ens_ref --workers 2 || bad "ensemble reference run"
for k in $(seq 1 "$kills"); do
  "$J" ensemble study.toml -o ens --workers 2 >/dev/null 2>&1 &
  pid=$!
  ms=$(((RANDOM * 32768 + RANDOM) % (run_ms / kills + 1)))
  sleep "$((ms / 1000)).$(printf '%03d' $((ms % 1000)))"
  pkill -KILL -P $pid 2>/dev/null
  kill -KILL $pid 2>/dev/null
  wait $pid 2>/dev/null
  # A worker forked as the driver died runs its sample to the end, holding the folder's lock.
  for _ in $(seq 1 1200); do
    { [ ! -e ens/.lock ] || flock -n ens/.lock true; } && break
    sleep 0.05
  done
  for f in ens/*/s*/*.h5; do [ -e "$f" ] || continue; opens "$f" || bad "ensemble killed (trial $k): $f does not open"; done
done
"$J" ensemble study.toml -o ens --workers 2 >/dev/null 2>&1 && ok || bad "ensemble rerun after $kills kills"
out=$($py "$here/tests/cli/compare_study.py" ens_ref ens) && ok || bad "ensemble after kills differs: $out"
echo "ensemble: $kills kills, then one rerun: $out"

# A file-size limit reached while writing a checkpoint: a clear error, exit 3, the last good
# checkpoint whole, and --resume (without the limit) finishes it.
limit=$(($(stat -c %s ref_relax.h5) * 9 / 10 / 1024))  # 1 KiB blocks: the last checkpoints do not fit
(ulimit -f $limit; "$J" relax p.h5 --gamma0 1e-3 --t-end 1e5 --checkpoint-interval 0.01 -o f.h5 >/dev/null 2>f.err)
rc=$?
[ $rc -eq 3 ] && grep -q "cannot write the output (File too large); f.h5 is left as it was" f.err && ok ||
  bad "file-size limit: rc $rc, $(cat f.err)"
if [ -e f.h5 ]; then
  opens f.h5 && ok || bad "file-size limit: the last checkpoint does not open"
  "$J" relax --resume -o f.h5 >/dev/null && ok || bad "file-size limit: --resume failed"
  out=$($cmp ref_relax.h5 f.h5 /relax/G_r --tol $RESUME_TOL) && ok || bad "file-size limit, resumed: $out"
else
  bad "file-size limit: no checkpoint was written before the limit"
fi
ls ./*.part >/dev/null 2>&1 && bad "a .part file was left behind" || ok

# Corrupted checkpoints: bytes flipped, the file cut short. --resume refuses and leaves it as it is.
"$J" relax p.h5 --gamma0 1e-3 --t-end 1e5 --max-steps 300 -o c.h5 >/dev/null 2>&1
off=$($py -c "import h5py; print(h5py.File('c.h5')['/checkpoint/y'].id.get_offset())")
cp c.h5 flip.h5
printf '\x5a' | dd of=flip.h5 bs=1 seek=$((off + 100)) conv=notrunc 2>/dev/null
cp flip.h5 flip.bak
expect() {  # expect RC PATTERN FILE
  local out rc
  out=$("$J" relax --resume -o "$3" 2>&1)
  rc=$?
  [ $rc -eq "$1" ] && grep -qE "$2" <<<"$out" && ok || bad "resume of $3: rc $rc, $out"
}
expect 3 "flip.h5: the file is corrupted \(its checksum does not match" flip.h5
cmp -s flip.h5 flip.bak && ok || bad "a refused resume changed flip.h5"
head -c $(($(stat -c %s c.h5) / 2)) c.h5 >cut.h5
cp cut.h5 cut.bak
expect 3 "cut.h5: the file is cut short" cut.h5
cmp -s cut.h5 cut.bak && ok || bad "a refused resume changed cut.h5"
# The seal itself damaged: HDF5 then reads the file as one without a checksum.
cp c.h5 seal.h5
printf 'X' | dd of=seal.h5 bs=1 seek=3 conv=notrunc 2>/dev/null
"$J" relax --resume -o seal.h5 --max-steps 0 >/dev/null 2>&1 && ok || bad "a file whose seal is damaged but data intact should resume"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
