#!/usr/bin/env bash
# End-to-end checks of the command line: the subcommands work together, bad input gives one
# clear line and the documented exit code, and nothing is left under an output name on failure.
set -u
J="$1"
case $J in /*) ;; *) J=$(pwd)/$J ;; esac
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

expect_rc() {  # expect_rc RC PATTERN -- command...
  local want=$1 pattern=$2
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$want" ]; then bad "rc $rc (want $want): $*"; echo "$out"; return; fi
  if [ -n "$pattern" ] && ! grep -qE -- "$pattern" <<<"$out"; then bad "output of '$*' lacks /$pattern/"; echo "$out"; return; fi
  ok
}

here=$(cd "$(dirname "$0")/../.." && pwd)

# wait_unlocked DIR: until no process holds the study folder's lock (at most 60 s).
wait_unlocked() {
  for _ in $(seq 1 1200); do
    { [ ! -e "$1/.lock" ] || flock -n "$1/.lock" true; } && break
    sleep 0.05
  done
}
# wait_done DIR K: until K samples of the study in DIR are done (at most 30 s).
wait_done() {
  for _ in $(seq 1 600); do
    [ "$(ls "$1"/*/s*/done 2>/dev/null | wc -l)" -ge "$2" ] && break
    sleep 0.05
  done
}
expect_rc 0 "prepared" -- "$J" prepare "$here/protocols/prepare.toml" --set N=64 --pressure 1e-2 -o "$T/p.h5"
expect_rc 0 "G0 \(Hessian\)" -- "$J" info "$T/p.h5"
# Seeds up to 2^53 (those the ensemble derives) are taken exactly.
expect_rc 0 "seed = 9003728644973410" -- "$J" prepare --N 16 --pressure 1e-2 --seed 9003728644973410 -o "$T/seed.h5"
expect_rc 2 "seed = '9007199254740993' is" -- "$J" prepare --N 16 --seed 9007199254740993 -o "$T/x.h5"
expect_rc 0 "relative difference" -- "$J" modulus "$T/p.h5" --dgamma 1e-8
expect_rc 0 "wrote 64" -- "$J" export "$T/p.h5" -o "$T/p.txt"
expect_rc 0 "imported 64" -- "$J" import "$T/p.txt" -o "$T/q.h5"
a=$("$J" info "$T/p.h5" | grep -E "pressure p|packing fraction|energy")
b=$("$J" info "$T/q.h5" | grep -E "pressure p|packing fraction|energy")
[ "$a" = "$b" ] && ok || bad "export/import changed the packing: '$a' vs '$b'"
# LAMMPS data and extended XYZ.
expect_rc 0 "wrote 64 disks to .*p.data \(lammps\)" -- "$J" export "$T/p.h5" -o "$T/p.data"
expect_rc 0 "imported 64 disks from .*p.data \(lammps\)" -- "$J" import "$T/p.data" -o "$T/ql.h5"
c=$("$J" info "$T/ql.h5" | grep -E "pressure p|packing fraction|energy|box")
d=$("$J" info "$T/p.h5" | grep -E "pressure p|packing fraction|energy|box")
[ "$c" = "$d" ] && ok || bad "the LAMMPS round trip changed the packing: '$c' vs '$d'"
expect_rc 0 "\(xyz\)" -- "$J" export "$T/p.h5" -o "$T/p.xyz"
[ "$(head -1 "$T/p.xyz")" = "64" ] && grep -q '^Lattice="' "$T/p.xyz" && ok || bad "the XYZ frame lacks its header"
expect_rc 2 "allowed: text, lammps, xyz" -- "$J" export "$T/p.h5" -o "$T/p.out" --format pdb
expect_rc 2 "not read back" -- "$J" import "$T/p.xyz" -o "$T/qx.h5"
printf 'title\n\n2 atoms\n\n0 3 xlo xhi\n0 3 ylo yhi\nAtoms # atomic\n\n1 1 0.5 0.5 0\n2 1 1.5 1.5 0\n' >"$T/bad.data"
expect_rc 3 "bad.data:7: atom style 'atomic'" -- "$J" import "$T/bad.data" -o "$T/qb.h5"
# Drawings: the picture, and its data agree with the packing file.
expect_rc 0 "drew .*pic.png \(packing\)" -- "$J" draw "$T/p.h5" -o "$T/pic.png"
[ -s "$T/pic.png" ] && ok || bad "draw wrote no picture"
drawn=$(/usr/bin/python3 -c "
import h5py,sys; f=h5py.File(sys.argv[1]); print(len(f['/contacts/i']), int(f['/disks/rattler'][:].sum()))" "$T/pic.drawing.h5")
want=$("$J" info "$T/p.h5" | sed -n -e 's/^  contacts *\([0-9]*\) .*/\1/p' -e 's/^  rattlers *\([0-9]*\)$/\1/p' | tr '\n' ' ' | sed 's/ $//')
[ "$drawn" = "$want" ] && ok || bad "the drawing's contacts and rattlers '$drawn' are not the file's '$want'"
expect_rc 2 "no frames, displacements" -- "$J" draw "$T/p.h5" -o "$T/pic2.png" --displacements

# Bad input: the key, the value and the allowed range; exit code 2; no output file.
expect_rc 2 "N = '1' is out of range; allowed range 2" -- "$J" prepare --N 1 -o "$T/x.h5"
expect_rc 2 "pressure = '0'.*exclusive" -- "$J" prepare --pressure 0 -o "$T/x.h5"
expect_rc 2 "pressure = '-1e-3'" -- "$J" prepare --set pressure=-1e-3 -o "$T/x.h5"
expect_rc 2 "alpha = '1.5'.*2 \.\.\. 10" -- "$J" prepare --alpha 1.5 -o "$T/x.h5"
expect_rc 2 "unknown key 'colour'" -- "$J" prepare --set colour=red -o "$T/x.h5"
expect_rc 2 "N = 'ten' is not an integer" -- "$J" prepare --N ten -o "$T/x.h5"
printf '[prepare]\nN = 64\nbogus = 1\n' >"$T/bad.toml"
expect_rc 2 "bad.toml:3: unknown key 'bogus'" -- "$J" prepare "$T/bad.toml" -o "$T/x.h5"
printf '[prepare]\nN = "many"\n' >"$T/bad2.toml"
expect_rc 2 "bad2.toml:2: key 'N' must be an integer" -- "$J" prepare "$T/bad2.toml" -o "$T/x.h5"
# A pressure the minimiser cannot reach within its budget.
expect_rc 4 "not converged.*max_fire_iterations" -- "$J" prepare --N 64 --pressure 1e-6 --max-fire-iterations 50 -o "$T/x.h5"
# Unwritable output: refused before any work.
expect_rc 3 "cannot write the output" -- "$J" prepare --N 64 -o "$T/no/such/dir/x.h5"
[ ! -e "$T/x.h5" ] && ok || bad "a failed run left $T/x.h5"
ls "$T" | grep -q '\.part$' && bad "a .part file was left behind" || ok

# Files that are not packings.
expect_rc 3 "not a readable HDF5 file" -- "$J" info "$T/missing.h5"
head -c 1000 "$T/p.h5" >"$T/trunc.h5"
expect_rc 3 "" -- "$J" info "$T/trunc.h5"
printf '# box 5 5 0\n1 2 0.5\n3 4\n' >"$T/bad.txt"
expect_rc 3 "bad.txt:3: expected three numbers" -- "$J" import "$T/bad.txt" -o "$T/y.h5"
# Coincident disks (and any closer than 1 % of their radius sum): both lines named.
printf '# box 5 5 0\n1 1 0.5\n3 3 0.5\n\n1 1 0.4\n' >"$T/same.txt"
expect_rc 3 "same.txt: the disks on lines 2 and 5 are 0 apart" -- "$J" import "$T/same.txt" -o "$T/y.h5"
printf '# box 5 5 0.1\n0.001 2 0.5\n4.996 2 0.5\n' >"$T/near.txt"
expect_rc 3 "near.txt: the disks on lines 2 and 3 are 0.005 apart" -- "$J" import "$T/near.txt" -o "$T/y.h5"
[ ! -e "$T/y.h5" ] && ok || bad "a refused import left $T/y.h5"

# Relaxation: a run, its event log, a plot, bad input, a failure that keeps the data, and
# an interruption (SIGINT) resumed to the same G_r as an uninterrupted run.
PY=/usr/bin/python3
expect_rc 0 "finished \(cvode\)" -- "$J" relax "$T/p.h5" "$here/protocols/relax.toml" --gamma0 1e-3 --t-end 1e3 -o "$T/r.h5"
expect_rc 0 "relaxation at t = 1000 tau0, strain 0.001 \(finished\)" -- "$J" draw "$T/r.h5" -o "$T/r.svg" --displacements
[ -s "$T/r.svg" ] && ok || bad "draw wrote no SVG"
expect_rc 0 "drew .*ev.png" -- "$J" events "$T/r.h5" --limit 0 --plot "$T/ev.png"
[ -s "$T/ev.png" ] && ok || bad "events --plot wrote no picture"
# A window of the event log: the pairs drawn are those that crossed in it.
expect_rc 0 "events at 0 <= t <= 10" -- "$J" draw "$T/r.h5" -o "$T/rw.png" --events 0:10
nw=$(/usr/bin/python3 -c "
import h5py,sys; e=h5py.File(sys.argv[1])['/events']; t=e['t'][:]
print(len({(i,j) for i,j,tt in zip(e['i'][:],e['j'][:],t) if tt<=10}), len(h5py.File(sys.argv[2])['/changes/i']))" "$T/r.h5" "$T/rw.drawing.h5")
set -- $nw
[ "$1" = "$2" ] && ok || bad "draw --events 0:10 drew $2 pairs, the log has $1"
expect_rc 2 "allowed: T1:T2" -- "$J" draw "$T/r.h5" -o "$T/rx.png" --events 10
# Frames in the H5MD layout, read by h5py through the H5MD paths alone; XYZ frames; a drawing of one.
expect_rc 0 "finished" -- "$J" startup "$T/p.h5" --gamma-dot 1e-4 --gamma-max 1e-2 --frame-every 10 -o "$T/sf.h5"
h5md=$(/usr/bin/python3 -c "
import h5py,sys; f=h5py.File(sys.argv[1]); a=f['/particles/all']; p=a['position']
e=a['box/edges/value'][-1]; n=len(a['radius'])
print(list(f['/h5md'].attrs['version']), a['box'].attrs['dimension'], list(a['box'].attrs['boundary']),
  p['value'].shape[1:], p['value'].attrs['unit'], p['time'].attrs['unit'], len(p['step']) == len(p['time']) == p['value'].shape[0],
  abs(e[1][0] - (f['/packing'].attrs['gamma'] + 1e-2) * e[1][1] % e[0][0]) < 1e-9 or abs(abs(e[1][0] - (f['/packing'].attrs['gamma'] + 1e-2) * e[1][1] % e[0][0]) - e[0][0]) < 1e-9)
" "$T/sf.h5")
[ "$h5md" = "[1, 1] 2 ['periodic', 'periodic'] (64, 2) mean diameter tau0 True True" ] && ok || bad "H5MD frames: '$h5md'"
nframes=$(/usr/bin/python3 -c "import h5py,sys; print(len(h5py.File(sys.argv[1])['/particles/all/position/time']))" "$T/sf.h5")
expect_rc 0 "wrote 64 disks in $nframes frames" -- "$J" export "$T/sf.h5" -o "$T/sf.xyz"
[ "$(grep -c '^Lattice=' "$T/sf.xyz")" = "$nframes" ] && ok || bad "the XYZ file lacks frames"
expect_rc 0 "at t = 1 tau0, strain 0.0001 \(frame 4 of $nframes\)" -- "$J" draw "$T/sf.h5" -o "$T/sf.png" --time 1
expect_rc 3 "stored no frames" -- "$J" export "$T/r.h5" -o "$T/r.xyz"
expect_rc 0 "summary: [0-9]+ makes, [0-9]+ breaks" -- "$J" events "$T/r.h5" --kind break --limit 3
expect_rc 0 "finished \(verlet\)" -- "$J" relax "$T/p.h5" --integrator verlet --dt 0.02 --t-end 20 -o "$T/v.h5"
expect_rc 0 "finished \\(modes\\)" -- "$J" relax "$T/p.h5" --integrator modes --dynamics linearised --t-end 1e3 -o "$T/m.h5"
expect_rc 0 "finished \\(cvode\\)" -- "$J" relax "$T/p.h5" --dynamics linearised --t-end 1e3 --rtol 1e-10 -o "$T/l.h5"
d=$($PY -c "
import h5py,sys,numpy as np
a=h5py.File(sys.argv[1])['/relax/G_r'][:]; b=h5py.File(sys.argv[2])['/relax/G_r'][:]
print('same' if np.max(np.abs(a-b)/np.abs(b)) < 1e-7 else 'differ %s' % np.max(np.abs(a-b)/np.abs(b)))" "$T/l.h5" "$T/m.h5")
[ "$d" = "same" ] && ok || bad "linearised CVODE and the normal modes $d"
expect_rc 2 "needs dynamics = 'linearised'" -- "$J" relax "$T/p.h5" --integrator modes -o "$T/x.h5"
expect_rc 0 "wrote" -- $PY "$here/src/analysis/plot_relax.py" "$T/r.h5" "$T/v.h5" -o "$T/g.png"
[ -s "$T/g.png" ] && ok || bad "no plot written"
expect_rc 2 "gamma0 = '2' is out of range" -- "$J" relax "$T/p.h5" --gamma0 2 -o "$T/x.h5"
# --help: every key of the library's key tables, typed, with its default and range.
expect_rc 0 "--rtol FLOAT +relative tolerance .*\(default 1e-08, in \[1e-14, 0.01\]\)" -- "$J" relax --help
expect_rc 0 "--max-fire-iterations INT .*\(default 50000000, in \[1, 1000000000000\]\)" -- "$J" prepare --help
expect_rc 0 "--gamma-dot FLOAT .*\[1 / tau0\] \(default 1e-06, in \[1e-14, 1\]; kept on --resume\)" -- "$J" startup --help
expect_rc 0 "--schedule TEXT .*\(default log\)" -- "$J" quasistatic --help
expect_rc 2 "integrator = 'rk4' \(allowed: cvode, esdirk, verlet, modes\)" -- "$J" relax "$T/p.h5" --integrator rk4 -o "$T/x.h5"
expect_rc 2 "t_end = 1 must be larger than t_min = 10" -- "$J" relax "$T/p.h5" --t-min 10 --t-end 1 -o "$T/x.h5"
expect_rc 3 "not a jamrheo packing file" -- "$J" relax "$T/r.h5" -o "$T/x.h5"
[ ! -e "$T/x.h5" ] && ok || bad "a refused relax run left $T/x.h5"
expect_rc 4 "step budget max_steps = 30 is spent at t = " -- "$J" relax "$T/p.h5" --max-steps 30 -o "$T/f.h5"
# --resume continues the stored run: a key that defines it cannot change, and the file stays.
expect_rc 2 "whose gamma0 = 1e-06 defines it \(given 1e-3\)" -- "$J" relax --resume -o "$T/f.h5" --gamma0 1e-3
st=$($PY -c "import h5py,sys; f=h5py.File(sys.argv[1]); print(f['/relax'].attrs['status'], len(f['/relax/t'])>1)" "$T/f.h5")
[ "$st" = "failed True" ] && ok || bad "a failed run should leave a valid file with status failed and its samples: '$st'"
# Second order at rtol 1e-11 is slow enough (about a second) to be interrupted early.
slow="--gamma0 1e-4 --t-end 1e3 --rtol 1e-11 --max-order 2"
"$J" relax "$T/p.h5" $slow -o "$T/i.h5" >/dev/null 2>&1 &
pid=$!
sleep 0.3
kill -INT $pid
wait $pid
rc=$?
[ "$rc" -eq 5 ] && ok || bad "SIGINT should stop relax with exit code 5, got $rc"
st=$($PY -c "import h5py,sys; print(h5py.File(sys.argv[1])['/relax'].attrs['status'])" "$T/i.h5")
[ "$st" = "interrupted" ] && ok || bad "an interrupted run should leave status interrupted: '$st'"
expect_rc 0 "finished \(cvode\)" -- "$J" relax --resume -o "$T/i.h5"
expect_rc 0 "finished \(cvode\)" -- "$J" relax "$T/p.h5" $slow -o "$T/u.h5"
d=$($PY -c "
import h5py,sys,numpy as np
a=h5py.File(sys.argv[1])['/relax/G_r'][1:]; b=h5py.File(sys.argv[2])['/relax/G_r'][1:]
print('same' if len(a)==len(b) and np.max(np.abs(a-b)/np.abs(b)) < 1e-7 else 'differ %s' % np.max(np.abs(a-b)/np.abs(b)))" "$T/i.h5" "$T/u.h5")
[ "$d" = "same" ] && ok || bad "resumed and uninterrupted G_r $d"
expect_rc 0 "already finished" -- "$J" relax --resume -o "$T/u.h5"

# Flow start-up.
expect_rc 0 "sigma/\\(G0 gamma\\)" -- "$J" startup "$T/p.h5" "$here/protocols/startup.toml" --gamma-dot 1e-3 --gamma-max 0.01 -o "$T/s.h5"
st=$($PY -c "
import h5py,sys,numpy as np
f=h5py.File(sys.argv[1]); g=f['/startup/gamma'][:]; t=f['/startup/t'][:]
print(f.attrs['schema'], f['/startup'].attrs['status'], np.allclose(g, 1e-3*t, rtol=1e-12), abs(g[-1]-0.01)<1e-12)" "$T/s.h5")
[ "$st" = "jamrheo/startup finished True True" ] && ok || bad "start-up file: '$st'"
expect_rc 0 "summary: [0-9]+ makes" -- "$J" events "$T/s.h5" --limit 2
# Episodes: every crossing is in one, and the file's excursions are readable by another reader.
out=$("$J" events "$T/s.h5" --view episodes --limit -1)
n_cross=$(grep -oE "^# .*: ([0-9]+) contact crossings in ([0-9]+) episodes" <<<"$out" | grep -oE "[0-9]+ contact" | grep -oE "[0-9]+")
sum_ep=$(grep -vE "^#" <<<"$out" | awk '{s += $6} END {print s + 0}')
n_file=$($PY -c "import h5py,sys,numpy as np; e=h5py.File(sys.argv[1])['/events']; x=e['excursion'][:]; print(len(x) if np.all(np.isnan(x) | (x >= 0)) else -1)" "$T/s.h5")
[ -n "$n_cross" ] && [ "$n_cross" = "$sum_ep" ] && [ "$n_cross" = "$n_file" ] && ok || bad "episodes: $n_cross crossings, $sum_ep in the episodes, $n_file in the file"
expect_rc 0 "band \\|delta\\| < 1.000e-02" -- "$J" events "$T/s.h5" --view episodes --band 1e-2 --limit 0
expect_rc 2 "--view = 'pairs' \\(allowed: crossings, episodes\\)" -- "$J" events "$T/s.h5" --view pairs
expect_rc 2 "gamma_max = 0.001 must be larger than gamma_min = 0.01" -- "$J" startup "$T/p.h5" --gamma-min 0.01 --gamma-max 0.001 -o "$T/x.h5"
expect_rc 2 "gamma_dot = '0' is out of range" -- "$J" startup "$T/p.h5" --gamma-dot 0 -o "$T/x.h5"

# Quasistatic shear.
expect_rc 0 "finished \\(log schedule, 40 strains" -- "$J" quasistatic "$T/p.h5" "$here/protocols/quasistatic.toml" --steps 40 -o "$T/qs.h5"
st=$($PY -c "import h5py,sys; f=h5py.File(sys.argv[1]); print(len(f['/quasistatic/gamma']), f['/quasistatic'].attrs['status'])" "$T/qs.h5")
[ "$st" = "41 finished" ] && ok || bad "quasistatic file: '$st'"
expect_rc 2 "schedule = 'random' \\(allowed: fixed, log\\)" -- "$J" quasistatic "$T/p.h5" --schedule random -o "$T/x.h5"
expect_rc 0 "finished" -- "$J" quasistatic "$T/p.h5" --steps 20 --frame-every 10 -o "$T/qf.h5"
expect_rc 0 "quasistatic shear at gamma = 0.01 \\(step 20, frame 2 of 3\\)" -- "$J" draw "$T/qf.h5" -o "$T/qf.png"
expect_rc 0 "wrote 64 disks in 3 frames" -- "$J" export "$T/qf.h5" -o "$T/qf.xyz"
qt=$(/usr/bin/python3 -c "import h5py,sys; t=h5py.File(sys.argv[1])['/particles/all/position/time']; print(['%.3g' % x for x in t[:]], 'unit' in t.attrs)" "$T/qf.h5")
[ "$qt" = "['0', '2.07e-06', '0.01'] False" ] && ok || bad "quasistatic frames are labelled '$qt'"
expect_rc 3 "stored no frames" -- "$J" draw "$T/qs.h5" -o "$T/qx.png"
# A quasistatic run that fails keeps every strain done, with status failed, and its soft modes.
expect_rc 4 "did not converge" -- "$J" quasistatic "$T/p.h5" --steps 20 --max-fire-iterations 1 --fire-tol 1e-30 -o "$T/qfail.h5"
st=$($PY -c "
import h5py, numpy as np, sys; g = h5py.File(sys.argv[1])['/quasistatic']; s = g['soft_mode'][:]
print(g.attrs['status'], len(g['gamma']) > 1, bool(np.all(s[np.isfinite(s)] > 0)) and np.isfinite(s).sum() > 1)" "$T/qfail.h5")
[ "$st" = "failed True True" ] && ok || bad "a failed quasistatic run: '$st'"
expect_rc 2 "gamma_min = 0.1 must be below gamma_max" -- "$J" quasistatic "$T/p.h5" --gamma-min 0.1 -o "$T/x.h5"

# Oscillation: one run, a sweep with its table, the linear response alone, resume, plots, errors.
expect_rc 0 "1.000e-02  1.000e-07" -- "$J" oscillate "$T/p.h5" --omega 1e-2 --gamma0 1e-7 --cycles 3 -o "$T/o.h5" --plot "$T/o.png"
st=$($PY -c "
import h5py,sys
f=h5py.File(sys.argv[1]); g=f['/oscillate']; c=g['cycles']
print(f.attrs['schema'], g.attrs['status'], len(g['t']), len(c['G_storage']), g['gamma_dot'].attrs['units'],
      abs(c['G_storage'][-1]/g.attrs['G0'] - 1) < 0.2)" "$T/o.h5")
[ "$st" = "jamrheo/oscillate finished 193 3 1 / tau0 True" ] && ok || bad "oscillation file: '$st'"
[ -s "$T/o.png" ] && ok || bad "no Lissajous picture"
expect_rc 0 "the sweep's table" -- "$J" oscillate "$T/p.h5" --omega 1e-3 --omega-max 1e-1 --omegas-per-decade 1 --gamma0 1e-7 --cycles 2 -o "$T/sw.h5"
st=$($PY -c "
import h5py,sys
f=h5py.File(sys.argv[1]); t=f['/sweep/table']; cols=list(t.attrs['columns'])
print(f.attrs['schema'], t.shape[0], f['/sweep'].attrs['complete'], cols[:4], list(f['/sweep'].attrs['files'])[2])" "$T/sw.h5")
[ "$st" = "jamrheo/oscillate-sweep 3 3 ['omega', 'gamma0', 'G_storage', 'G_loss'] sw/002_omega1.000e-01_gamma01.000e-07.h5" ] && ok || bad "sweep file: '$st'"
expect_rc 0 "\(done earlier\)" -- "$J" oscillate "$T/p.h5" --omega 1e-3 --omega-max 1e-1 --omegas-per-decade 1 --gamma0 1e-7 --cycles 2 -o "$T/sw.h5" --resume
expect_rc 0 "drew" -- "$J" oscillate "$T/p.h5" --omega 1e-6 --omega-max 1 --linear -o "$T/lin.h5" --plot "$T/lin.png"
expect_rc 0 "oscillation at t = " -- "$J" draw "$T/o.h5" -o "$T/od.png"
expect_rc 0 "0 contact crossings \\(status finished\\)" -- "$J" events "$T/o.h5"
expect_rc 2 "omega_max = 0.0001 must be above omega = 0.001" -- "$J" oscillate "$T/p.h5" --omega-max 1e-4 -o "$T/x.h5"
expect_rc 2 "points_per_cycle = '16' is out of range" -- "$J" oscillate "$T/p.h5" --points-per-cycle 16 -o "$T/x.h5"
expect_rc 2 "oscillate --linear" -- "$J" oscillate "$T/p.h5" --integrator modes -o "$T/x.h5"

# Shear reversal: the turns, n_cc against the network at the turn, resume, draw, errors.
expect_rc 0 "reversed at gamma = 0.01 \\(t = 100, 300\\)" -- "$J" reverse "$T/p.h5" --gamma-dot 1e-4 --gamma-reverse 0.01 --gamma-end -0.01 --legs 3 -o "$T/rv.h5"
st=$($PY -c "
import h5py,sys
f=h5py.File(sys.argv[1]); g=f['/reversal']
print(f.attrs['schema'], list(g['turns'][:]), round(float(g['gamma'][-1]), 12), g['n_cc_turn'][0], g['n_cc_turn'][-1] > 0)" "$T/rv.h5")
[ "$st" = "jamrheo/reversal [100.0, 300.0] 0.01 0.0 True" ] && ok || bad "reversal file: '$st'"
expect_rc 0 "already finished" -- "$J" reverse --resume -o "$T/rv.h5"
expect_rc 0 "shear reversal at t = 500 tau0, strain 0.01" -- "$J" draw "$T/rv.h5" -o "$T/rv.png"
expect_rc 2 "gamma_reverse = 1e-07 must be larger than gamma_min = 1e-06" -- "$J" reverse "$T/p.h5" --gamma-reverse 1e-7 -o "$T/x.h5"
expect_rc 2 "legs = '4' is out of range" -- "$J" reverse "$T/p.h5" --legs 4 -o "$T/x.h5"

# Creep: arrest at sigma / G0, the file, resume, draw, errors.
expect_rc 0 "J G0 = gamma G0 / sigma = 1.00" -- "$J" creep "$T/p.h5" --sigma 1e-8 --t-end 1e5 -o "$T/cr.h5"
st=$($PY -c "
import h5py,sys
f=h5py.File(sys.argv[1]); g=f['/creep']
print(f.attrs['schema'], g.attrs['sigma'], g['t'][0], g['gamma'][0], round(float(g['compliance_times_G0'][-1]), 4), g['sigma_box'].attrs['units'])" "$T/cr.h5")
[ "$st" = "jamrheo/creep 1e-08 0.0 0.0 1.0 k0" ] && ok || bad "creep file: '$st'"
expect_rc 0 "already finished" -- "$J" creep --resume -o "$T/cr.h5"
expect_rc 0 "creep at t = 1e\+05 tau0, strain" -- "$J" draw "$T/cr.h5" -o "$T/cr.png"
expect_rc 0 "0 contact crossings" -- "$J" events "$T/cr.h5"
expect_rc 2 "integrator = 'verlet': under an imposed stress" -- "$J" creep "$T/p.h5" --integrator verlet -o "$T/x.h5"
expect_rc 2 "sigma = '2' is out of range" -- "$J" creep "$T/p.h5" --sigma 2 -o "$T/x.h5"

# Every protocol file shipped in protocols/ loads and runs (shortened); studies are checked.
"$J" prepare --N 32 --pressure 1e-2 -o "$T/tiny.h5" >/dev/null
for f in "$here"/protocols/*.toml; do
  if grep -q '^\[study\]' "$f"; then
    expect_rc 0 "samples; 0 done" -- "$J" ensemble "$f" -o "$T/dry" --dry-run
    continue
  fi
  case $(basename "$f") in
    prepare*) args=(prepare "$f" --N 16) ;;
    *relax*) args=(relax "$T/tiny.h5" "$f" --t-end 1 --set t_min=0.1) ;;
    *startup*) args=(startup "$T/tiny.h5" "$f" --set gamma_max=2e-6 --set gamma_min=1e-6) ;;
    *creep*) args=(creep "$T/tiny.h5" "$f" --t-end 1) ;;
    *reverse*) args=(reverse "$T/tiny.h5" "$f" --gamma-dot 1e-3 --gamma-reverse 1e-4 --gamma-min 1e-5) ;;
    *oscillate*) args=(oscillate "$T/tiny.h5" "$f" --cycles 1 --omega 0.1 --omega-max 0 --gamma0 1e-6 --gamma0-max 0) ;;
    *) args=(quasistatic "$T/tiny.h5" "$f" --steps 3 --gamma-max 0.002) ;;
  esac
  expect_rc 0 "" -- "$J" "${args[@]}" -o "$T/proto.h5" --overwrite
done

# Ensembles: the same per-sample results with 1 and 2 workers and with 1 and 2 MPI ranks; a study
# stopped midway resumes without redoing finished samples; a failing sample is reported and the
# rest finish.
cat >"$T/study.toml" <<'EOS'
[study]
name = "cli"
seed = 3
packings = 3
N = [16, 32]
pressure = 1e-2
protocols = ["relax", "startup", "quasistatic"]
[relax]
t_end = 1e3
[startup]
gamma_dot = [1e-3]
gamma_min = 1e-4
gamma_max = 1e-2
[quasistatic]
steps = 20
gamma_min = 1e-6
EOS
expect_rc 0 "6 samples: 6 done now" -- "$J" ensemble "$T/study.toml" -o "$T/e1" --workers 1
expect_rc 0 "6 samples: 6 done now" -- "$J" ensemble "$T/study.toml" -o "$T/e2" --workers 2
expect_rc 0 "compared 24 files: 0 differences" -- "$here/tests/cli/compare_study.py" "$T/e1" "$T/e2"
expect_rc 0 "6 done before" -- "$J" ensemble "$T/study.toml" -o "$T/e2"
if command -v taskset >/dev/null; then
  expect_rc 0 "; 1 local worker$" -- taskset -c 0 "$J" ensemble "$T/study.toml" -o "$T/e2"
fi
sed 's/seed = 3/seed = 4/' "$T/study.toml" >"$T/study4.toml"
expect_rc 2 "holds another study" -- "$J" ensemble "$T/study4.toml" -o "$T/e2"
printf '[study]\nN = 16\npressure = 1e-2\n[relax]\nt_ned = 5\n' >"$T/badstudy.toml"
expect_rc 2 "badstudy.toml \[relax\]: unknown key 't_ned'" -- "$J" ensemble "$T/badstudy.toml" -o "$T/e3"
if "$J" --version >/dev/null && command -v mpirun >/dev/null && ldd "$J" | grep -q libmpi; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  # OpenMPI keeps allocations until exit: leak reports of a sanitizer build would be its own.
  mpi_asan="${ASAN_OPTIONS:-}:detect_leaks=0"
  expect_rc 0 "6 samples: 6 done now" -- env ASAN_OPTIONS="$mpi_asan" mpirun -np 1 "$J" ensemble "$T/study.toml" -o "$T/m1"
  expect_rc 0 "2 MPI ranks" -- env ASAN_OPTIONS="$mpi_asan" mpirun -np 2 "$J" ensemble "$T/study.toml" -o "$T/m2"
  expect_rc 0 "compared 24 files: 0 differences" -- "$here/tests/cli/compare_study.py" "$T/e1" "$T/m1"
  expect_rc 0 "compared 24 files: 0 differences" -- "$here/tests/cli/compare_study.py" "$T/e1" "$T/m2"
  # An MPI rank killed mid-study: the job ends, the finished samples stay, and the rerun names
  # the samples that were lost and finishes them.
  sed 's/packings = 3/packings = 8/' "$T/study.toml" >"$T/mk.toml"
  env ASAN_OPTIONS="$mpi_asan" mpirun -np 2 "$J" ensemble "$T/mk.toml" -o "$T/mk" >"$T/mk.log" 2>&1 &
  mpid=$!
  wait_done "$T/mk" 2
  for p in $(pgrep -f "ensemble $T/mk.toml"); do
    tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" && kill -KILL "$p"
  done
  wait $mpid
  rc=$?
  ndone=$(ls "$T"/mk/*/s*/done 2>/dev/null | wc -l)
  [ "$rc" -ne 0 ] && [ "$ndone" -ge 2 ] && [ "$ndone" -lt 16 ] && ok ||
    bad "killing rank 1: rc $rc, $ndone samples done: $(tail -3 "$T/mk.log")"
  # The rerun names the sample folders left without a marker; a rank killed between two samples
  # leaves none, and then the rerun only finishes what is missing.
  lost=0
  for d in "$T"/mk/*/s*; do [ -e "$d/done" ] || [ -e "$d/failed" ] || lost=$((lost + 1)); done
  if [ "$lost" -gt 0 ]; then lost_pattern="ended without a result \(interrupted, killed, or on a lost MPI rank\): N[0-9]+_p.*continued now"
  else lost_pattern="16 samples: [0-9]+ done now"; fi
  expect_rc 0 "$lost_pattern" -- env ASAN_OPTIONS="$mpi_asan" mpirun -np 2 "$J" ensemble "$T/mk.toml" -o "$T/mk"
  "$J" ensemble "$T/mk.toml" -o "$T/mkref" --workers 2 >/dev/null 2>&1
  expect_rc 0 "compared 64 files: 0 differences" -- "$here/tests/cli/compare_study.py" "$T/mkref" "$T/mk"
else
  bad "jamrheo was built without MPI, or mpirun is missing: the MPI equivalence is untested"
fi
# Stopped midway: SIGINT once two samples are done.
sed 's/packings = 3/packings = 8/' "$T/study.toml" >"$T/study8.toml"
"$J" ensemble "$T/study8.toml" -o "$T/k" --workers 1 >"$T/k.log" 2>&1 &
pid=$!
wait_done "$T/k" 2
kill -INT $pid
wait $pid
rc=$?
[ "$rc" -eq 5 ] && ok || bad "SIGINT should stop an ensemble with exit code 5, got $rc"; 
ndone=$(ls "$T"/k/*/s*/done | wc -l)
[ "$ndone" -ge 2 ] && [ "$ndone" -lt 16 ] && ok || bad "stopped study has $ndone finished samples"
stamp=$(stat -c %Y.%n "$T"/k/*/s*/done | sort)
expect_rc 0 "16 samples: $((16 - ndone)) done now, $ndone done before, 0 failed" -- "$J" ensemble "$T/study8.toml" -o "$T/k"
[ "$stamp" = "$(stat -c %Y.%n $(sed 's/^[0-9]*\.//' <<<"$stamp") | sort)" ] && ok || bad "a finished sample was redone"
"$J" ensemble "$T/study8.toml" -o "$T/k8" --workers 2 >/dev/null 2>&1
expect_rc 0 "compared 64 files: 0 differences" -- "$here/tests/cli/compare_study.py" "$T/k8" "$T/k"
# Killed outright (SIGKILL to the driver and its workers): the samples in flight are redone.
"$J" ensemble "$T/study8.toml" -o "$T/kk" --workers 2 >/dev/null 2>&1 &
pid=$!
wait_done "$T/kk" 3
pkill -KILL -P $pid
kill -KILL $pid
wait $pid 2>/dev/null
wait_unlocked "$T/kk"  # a worker forked as the driver died finishes its sample first
ndone=$(ls "$T"/kk/*/s*/done | wc -l)
[ "$ndone" -lt 16 ] && ok || bad "the study finished before it could be killed"
expect_rc 0 "$ndone done before, 0 failed" -- "$J" ensemble "$T/study8.toml" -o "$T/kk"
expect_rc 0 "compared 64 files: 0 differences" -- "$here/tests/cli/compare_study.py" "$T/k8" "$T/kk"
# A sample killed in the middle of a long run continues on the rerun: its packing and finished
# relaxation are kept, the start-up resumes from its last checkpoint and ends where an
# uninterrupted one does (to the integration tolerance, not bit for bit).
cat >"$T/cont.toml" <<'EOS'
[study]
name = "continue"
seed = 5
packings = 1
N = 64
pressure = 1e-3
protocols = ["relax", "startup"]
continue_after = 0
[relax]
t_end = 1e3
[startup]
gamma_dot = [1e-7]
gamma_min = 1e-5
gamma_max = 2e-2
checkpoint_interval = 0.3
EOS
expect_rc 0 "1 samples: 1 done now" -- "$J" ensemble "$T/cont.toml" -o "$T/cref" --workers 1
"$J" ensemble "$T/cont.toml" -o "$T/ck" --workers 1 >/dev/null 2>&1 &
pid=$!
cs="$T/ck/N64_p1.000e-03_a2/s0000"
for _ in $(seq 1 600); do [ -e "$cs/startup_g1e-07.h5" ] && break; sleep 0.05; done
sleep 1
pkill -KILL -P $pid
kill -KILL $pid
wait $pid 2>/dev/null
wait_unlocked "$T/ck"
[ -e "$cs/startup_g1e-07.h5" ] && [ ! -e "$cs/done" ] && ok || bad "the start-up was not caught in flight"
stamp=$(stat -c %Y.%N "$cs/packing.h5" "$cs/relax.h5")
expect_rc 0 "N64_p1.000e-03_a2/s0000; continued now" -- "$J" ensemble "$T/cont.toml" -o "$T/ck" --workers 1
[ "$stamp" = "$(stat -c %Y.%N "$cs/packing.h5" "$cs/relax.h5")" ] && ok || bad "the kept packing or relaxation was rewritten"
grep -q "startup_g1e-07.h5 continued from its checkpoint" "$cs/log.txt" && grep -q "kept the finished run .*relax.h5" "$cs/log.txt" &&
  ok || bad "the continued sample's log: $(grep jamrheo: "$cs/log.txt")"
expect_rc 0 "agree" -- /usr/bin/python3 -c "
import h5py, numpy as np, sys
a = h5py.File('$T/cref/N64_p1.000e-03_a2/s0000/startup_g1e-07.h5')['startup']
b = h5py.File('$cs/startup_g1e-07.h5')['startup']
assert a['gamma'].shape == b['gamma'].shape, 'output grids differ'
ds = np.max(np.abs(a['sigma_xy'][:] - b['sigma_xy'][:])) / np.max(np.abs(a['sigma_xy'][:]))
dp = np.max(np.abs(a['p'][:] - b['p'][:])) / np.max(np.abs(a['p'][:]))
good = ds < 5e-3 and dp < 1e-4
print('agree' if good else 'differ', ds, dp)
sys.exit(0 if good else 1)"
# Impossible physics gets a diagnosis: a packing below jamming, a strain that unjams a packing.
printf '# box 8 8 0\n1 1 0.5\n3 1 0.7\n5 1 0.5\n7 1 0.7\n1 5 0.7\n3 5 0.5\n5 5 0.7\n7 5 0.5\n' >"$T/loose.txt"
expect_rc 0 "imported 8" -- "$J" import "$T/loose.txt" -o "$T/loose.h5"
nj="loose.h5: the packing is not jammed: all 8 disks are rattlers"
expect_rc 2 "$nj" -- "$J" modulus "$T/loose.h5"
expect_rc 2 "$nj" -- "$J" relax "$T/loose.h5" -o "$T/lr.h5"
expect_rc 2 "$nj" -- "$J" startup "$T/loose.h5" -o "$T/ls.h5"
expect_rc 2 "$nj" -- "$J" quasistatic "$T/loose.h5" -o "$T/lq.h5"
"$J" prepare --N 16 --pressure 1e-7 --seed 1 -o "$T/p7.h5" >/dev/null
expect_rc 0 "unjammed                at [0-9]+ of the strains, first at gamma = [0-9.]+e-0[0-9]" -- "$J" quasistatic "$T/p7.h5" \
  --schedule fixed --gamma-step 1e-3 --gamma-max 0.03 -o "$T/q7.h5"
# ... and the strain it names is the file's, a strain of the schedule at which the stress is zero.
st=$($PY -c "
import h5py, sys
q = h5py.File(sys.argv[1])['quasistatic']
g0, g, s = q.attrs['first_unjammed_gamma'], q['gamma'][:], q['sigma_xy'][:]
k = [i for i in range(len(g)) if abs(g[i] - g0) < 1e-12]
print(f'{g0:.4e}', len(k) == 1 and s[k[0]] == 0.0)" "$T/q7.h5")
"$J" quasistatic "$T/p7.h5" --schedule fixed --gamma-step 1e-3 --gamma-max 0.03 -o "$T/q7b.h5" 2>&1 |
  grep -q "first at gamma = ${st% *}: no contact" && [ "${st#* }" = "True" ] && ok ||
  bad "the first unjammed strain printed is not the file's unjammed strain: '$st'"
# Two runs on one folder: the second refuses at once, naming the first; the first is untouched.
"$J" ensemble "$T/study8.toml" -o "$T/lk" --workers 1 >"$T/lk.log" 2>&1 &
pid=$!
wait_done "$T/lk" 1
expect_rc 3 "another run is writing this folder \(pid $pid on $(hostname)" -- "$J" ensemble "$T/study8.toml" -o "$T/lk" --workers 1
wait $pid
rc=$?
[ "$rc" -eq 0 ] && grep -q "16 samples: 16 done now, 0 done before, 0 failed" "$T/lk.log" && ok ||
  bad "the first run on a folder was disturbed by a second (rc $rc): $(tail -3 "$T/lk.log")"
# A failing sample: the low pressure cannot be prepared within this budget; the others finish.
cat >"$T/fail.toml" <<'EOS'
[study]
packings = 2
N = 16
pressure = [1e-1, 1e-5]
prepare_attempts = 1
[prepare]
max_fire_iterations = 1500
[relax]
t_end = 10
EOS
expect_rc 6 "2 done now, 0 done before, 2 failed" -- "$J" ensemble "$T/fail.toml" -o "$T/f"
grep -q "max_fire_iterations" "$T"/f/N16_p1.000e-05_a2/s0000/failed && ok || bad "the failed marker lacks the error"
[ -e "$T"/f/N16_p1.000e-01_a2/s0001/relax.h5 ] && ok || bad "the samples that can run did not"

# The smoke study end to end: ensemble, analysis file, report and the paper's figures.
expect_rc 0 "12 samples: 12 done now" -- "$J" ensemble "$here/protocols/smoke.toml" -o "$T/smoke"
expect_rc 0 "## Exponents" -- "$J" analyze "$T/smoke" --bootstrap 20
for fig in fig1_stress_strain fig2_relaxation fig3_collapses fig4_quasistatic fig5_softening fig7_contact_changes fig8_startup \
  fig9_linear_window; do
  [ -s "$T/smoke/analysis/$fig.png" ] && [ -s "$T/smoke/analysis/$fig.pdf" ] && ok || bad "analyze did not plot $fig"
done
st=$($PY -c "
import h5py,sys; f=h5py.File(sys.argv[1]); c=f['/conditions']
e=f['/exponents']; n=len(e['value'])
assert all(len(e[k]) == n for k in ('se', 'ci_low', 'ci_high', 'weighted', 'weighted_se', 'systematic'))
assert all(len(c[k]) == len(c['N']) for k in ('gamma_dot_dagger', 'gamma_dot_dagger_median', 'gamma_dot_dagger_median_se'))
import json
j = json.load(open(sys.argv[2]))
ids = [x['id'] for x in j['exponents']]
assert len(ids) == n and len(set(ids)) == n, ids
assert [e.attrs[f'e{k}_id'] for k in range(n)] == ids
need = {'mu', 'lambda', 'theta_fit', 'theta_mu_over_lambda', 'nu_harmonic', 'tau', 'one_plus_lambda'}
assert need <= set(ids), need - set(ids)
assert all(x['primary'] == (x['id'] in need | {'nu_hertz', 'gamma_cc_p', 'gamma_cc_N', 'kappa'}) for x in j['exponents']), ids
assert all(set(x) >= {'value', 'se', 'systematic', 'estimator', 'paper', 'n_packings'} for x in j['exponents'])
print(f.attrs['schema'], list(c['samples'][:]), c['gamma_dagger'].shape, j['packings'])" "$T/smoke/analysis/analysis.h5" "$T/smoke/analysis/exponents.json")
[ "$st" = "jamrheo/analysis [3, 3, 3, 3] (4, 3) 12" ] && ok || bad "analysis file and exponents.json: '$st'"
# The ensemble as it grows: the first K packings of each condition.
expect_rc 0 "Only the first 1 packings of each condition" -- "$J" analyze "$T/smoke" --max-packings 1 --bootstrap 0 --no-plots -o "$T/smoke1"
[ "$($PY -c "import json,sys; print(json.load(open(sys.argv[1]))['packings'])" "$T/smoke1/exponents.json")" = 4 ] && ok ||
  bad "--max-packings 1 did not analyse one packing per condition"
expect_rc 7 "analysis.h5 exists and is kept" -- "$J" analyze "$T/smoke" --max-packings 1 --no-plots -o "$T/smoke1"
grep -q "| 64 | 0.001 | 2 | 3 |" "$T/smoke/analysis/report.md" && ok || bad "report lacks the N = 64, p = 1e-3 row"
# Fig. 2 from a study with a list of amplitudes and stored frames: the amplitudes' curves and the
# displacement panels, and the report's table of plateaus.
cat >"$T/amp.toml" <<'EOS'
[study]
name = "amp"
packings = 2
N = 16
pressure = 1e-2
protocols = ["relax"]
[relax]
gamma0 = [1e-6, 1e-4]
t_end = 1e3
frame_every = 4
EOS
expect_rc 0 "2 samples: 2 done now" -- "$J" ensemble "$T/amp.toml" -o "$T/amp" --workers 1
expect_rc 0 "wrote .*fig2_relaxation.png" -- "$J" analyze "$T/amp" --bootstrap 5
grep -q "| N16_p1.000e-02_a2 | 0.0001 | 2 |" "$T/amp/analysis/report.md" && ok || bad "report lacks the amplitude rows"
# Fig. 4's dashed curves from another study's analysis (here the same one).
expect_rc 0 "wrote .*f4plots/fig4_quasistatic.png" -- $PY "$here/src/analysis/plot_study.py" "$T/smoke/analysis/analysis.h5" \
  -o "$T/f4plots" --fixed-steps "$T/smoke/analysis/analysis.h5"
grep -q "| onset collapse sigma/(G0 gamma) against gamma / p^nu, harmonic | nu |" "$T/smoke/analysis/report.md" && ok ||
  bad "report lacks nu's onset collapse"
# The cost estimate: the smoke study measured its own runs; paper-small calibrated on them.
expect_rc 0 "N64_p1.000e-03_a2 \| 3 \| 3 \| .* \| finished \|" -- "$J" ensemble "$here/protocols/smoke.toml" -o "$T/smoke" --dry-run
grep -q '^"prepare" = ' "$T/smoke/N64_p1.000e-03_a2/s0000/done" && grep -q '^\[protocol_seconds\]' "$T/smoke/N64_p1.000e-03_a2/s0000/done" && ok ||
  bad "the marker lacks its protocol times"
expect_rc 0 "core-hours to do \(0 done\); on 4 workers" -- "$J" ensemble "$here/protocols/paper-small.toml" -o "$T/ps" --dry-run \
  --calibrate-from "$T/smoke" --workers 4
if "$J" ensemble "$here/protocols/paper-small.toml" -o "$T/ps" --dry-run --calibrate-from "$T/smoke" | grep -q "not counted"; then
  bad "a protocol the smoke study ran is not calibrated"
else ok; fi
mkdir -p "$T/not_a_study"
expect_rc 3 "not a study folder \\(no study.toml\\) to calibrate the cost model on" -- "$J" ensemble \
  "$here/protocols/paper-small.toml" -o "$T/ps" --dry-run --calibrate-from "$T/not_a_study"
expect_rc 2 "--nu-drop-max = 0.1 must exceed --nu-drop-min = 0.5" -- "$J" analyze "$T/smoke" --nu-drop-min 0.5 \
  --nu-drop-max 0.1 --no-plots
# A creep study: one stress per packing, the mean compliance and the fraction arrested.
cat >"$T/creep_study.toml" <<'EOS'
[study]
packings = 3
N = 16
pressure = 1e-2
protocols = ["creep"]
[creep]
sigma = 1e-6
t_end = 1e4
EOS
expect_rc 0 "3 samples: 3 done now" -- "$J" ensemble "$T/creep_study.toml" -o "$T/cs" --workers 2
expect_rc 0 "Creep: the compliance of the ensemble mean" -- "$J" analyze "$T/cs" --bootstrap 20
st=$($PY -c "
import h5py,sys; f=h5py.File(sys.argv[1]); g=f['/condition/N16_p1.000e-02_a2/creep']
print(g['n'][-1], g.attrs['arrested_fraction'], round(float(g['J_G0'][0] / g['J_G0'][-1]), 3) < 0.01)" "$T/cs/analysis/analysis.h5")
[ "$st" = "3 1.0 True" ] && ok || bad "creep analysis: '$st'"
[ -s "$T/cs/analysis/fig_creep.png" ] && ok || bad "analyze did not plot fig_creep"
printf '[study]\nN = 16\npressure = 1e-2\nprotocols = ["reverse"]\n' >"$T/rev_study.toml"
expect_rc 2 "'reverse' is not a protocol of a study \(allowed: relax, startup, quasistatic, oscillate, creep" -- "$J" ensemble "$T/rev_study.toml" -o "$T/x"

mkdir -p "$T/empty"
expect_rc 3 "not a study folder" -- "$J" analyze "$T/empty" --no-plots

# A study's digest (benchmarks/study_digest.py): packed in two parts, unpacked, it analyses to
# the same numbers, bit for bit, and a rerun of the study on it runs nothing again. Its start-ups
# stop at a final strain per rate; its relaxations come at two amplitudes.
cat >"$T/dg.toml" <<'EOS'
[study]
packings = 3
N = 16
pressure = [1e-2, 1e-3]
protocols = ["relax", "startup", "quasistatic"]
[relax]
t_end = 100
gamma0 = [1e-6, 1e-5]
[startup]
gamma_dot = [1e-3, 1e-4]
gamma_max = [1e-2, 1e-3]
[quasistatic]
gamma_max = 1e-3
steps = 20
EOS
DG="$PY $here/benchmarks/study_digest.py"
expect_rc 0 "6 samples: 6 done now" -- "$J" ensemble "$T/dg.toml" -o "$T/dg" --workers 2
mkdir -p "$T/dg_half" && cp "$T/dg/study.toml" "$T/dg_half/" && cp -r "$T/dg/N16_p1.000e-02_a2" "$T/dg_half/"
expect_rc 0 "3 samples with 6 start-ups \(0 in earlier parts, 3 done" -- $DG pack "$T/dg_half" "$T/dg1.h5"
expect_rc 0 "3 samples with 6 start-ups \(3 in earlier parts, 6 done" -- $DG pack "$T/dg" "$T/dg2.h5" "$T/dg1.h5"
st=$($PY -c "
import h5py, sys
g = [h5py.File(sys.argv[1] + '/N16_p1.000e-02_a2/s0000/startup_g' + r + '.h5')['startup/gamma'][-1] for r in ('0.001', '0.0001')]
print(' '.join(f'{x:.12g}' for x in g))" "$T/dg")
[ "$st" = "0.01 0.001" ] && ok || bad "the start-ups do not end at their own gamma_max: '$st'"
expect_rc 0 "^\| 1e-04 \| 0.001 \| 6 \|" -- $PY "$here/benchmarks/startup_study_table.py" "$T/dg"
expect_rc 0 "6 samples unpacked from 2 digest" -- $DG unpack "$T/dg1.h5" "$T/dg2.h5" "$T/dg_un"
expect_rc 0 "6 done before" -- "$J" ensemble "$T/dg.toml" -o "$T/dg_un"
expect_rc 0 "## Exponents" -- "$J" analyze "$T/dg" --no-plots -o "$T/dg_a"
expect_rc 0 "## Exponents" -- "$J" analyze "$T/dg_un" --no-plots -o "$T/dg_un_a"
st=$($PY -c "
import h5py, numpy as np, sys
a, b = h5py.File(sys.argv[1]), h5py.File(sys.argv[2])
names = []
a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
diff = [n for n in names if not np.array_equal(a[n][()], b[n][()], equal_nan=a[n].dtype.kind == 'f')]
print(len(names) > 50, diff, 'relax_amplitudes' in a['condition/N16_p1.000e-02_a2'])" "$T/dg_a/analysis.h5" "$T/dg_un_a/analysis.h5")
[ "$st" = "True [] True" ] && ok || bad "analysis of the unpacked digest differs: '$st'"
mkdir -p "$T/dg_other" && sed 's/packings = 3/packings = 4/' "$T/dg/study.toml" >"$T/dg_other/study.toml"
expect_rc 1 "dg1.h5: digests another study" -- $DG pack "$T/dg_other" "$T/dg3.h5" "$T/dg1.h5"

# A run never destroys what the user has: an output that is an input (the same path, a symlink,
# a hard link, another spelling) is refused before any work, exit 2, and the input is untouched.
cp "$T/p.h5" "$T/own.h5"
ln -s own.h5 "$T/own_link.h5"
ln "$T/own.h5" "$T/own_hard.h5"
own_sum=$(sha256sum <"$T/own.h5")
for o in own.h5 own_link.h5 own_hard.h5 "./sub/../own.h5"; do
  mkdir -p "$T/sub"
  expect_rc 2 "the output $o is the input own.h5" -- env -C "$T" "$J" relax own.h5 --gamma0 1e-6 --t-end 1 -o "$o"
done
expect_rc 2 "is the input" -- env -C "$T" "$J" startup own.h5 --gamma-dot 1e-3 --gamma-max 1e-5 -o own_link.h5
expect_rc 2 "is the input" -- env -C "$T" "$J" quasistatic own.h5 --steps 3 -o own_hard.h5
expect_rc 2 "is the input" -- env -C "$T" "$J" oscillate own.h5 --cycles 1 -o own_link.h5
expect_rc 2 "is the input" -- env -C "$T" "$J" export own.h5 -o own_link.h5 --format text
expect_rc 2 "is the input" -- env -C "$T" "$J" import own.h5 -o own_hard.h5
cp "$here/protocols/prepare.toml" "$T/proto_in.toml"
expect_rc 2 "is the input proto_in.toml" -- env -C "$T" "$J" prepare proto_in.toml -o proto_in.toml
expect_rc 2 "is the input" -- env -C "$T" "$J" draw own.drawing.h5 -o own.png
[ "$own_sum" = "$(sha256sum <"$T/own.h5")" ] && cmp -s "$here/protocols/prepare.toml" "$T/proto_in.toml" && ok ||
  bad "a refused output changed its input"
[ ! -e "$T/own.png" ] && ok || bad "a refused draw wrote its picture"

# An existing output is kept (exit 7, naming --overwrite and --resume) unless the user says so.
expect_rc 0 "" -- "$J" relax "$T/p.h5" --gamma0 1e-6 --t-end 10 -o "$T/kept.h5"
kept_sum=$(sha256sum <"$T/kept.h5")
expect_rc 7 "kept.h5 exists and is kept; --overwrite replaces it, --resume continues" -- \
  "$J" relax "$T/p.h5" --gamma0 1e-6 --t-end 5 -o "$T/kept.h5"
expect_rc 7 "exists and is kept; --overwrite replaces it$" -- "$J" prepare --N 16 -o "$T/kept.h5"
expect_rc 7 "exists and is kept" -- "$J" export "$T/p.h5" -o "$T/p.txt"
[ "$kept_sum" = "$(sha256sum <"$T/kept.h5")" ] && ok || bad "a kept output was changed"
expect_rc 0 "" -- "$J" relax "$T/p.h5" --gamma0 1e-6 --t-end 5 -o "$T/kept.h5" --overwrite
[ "$kept_sum" != "$(sha256sum <"$T/kept.h5")" ] && ok || bad "--overwrite did not replace the output"
expect_rc 2 "give one of them" -- "$J" relax "$T/p.h5" -o "$T/kept.h5" --overwrite --resume

# --resume continues only a run of the subcommand asked for, and of the packing given.
expect_rc 2 "--resume of a startup run, but the file is a relax file" -- \
  "$J" startup "$T/p.h5" --gamma-dot 1e-6 -o "$T/kept.h5" --resume
expect_rc 2 "of another packing" -- "$J" relax "$T/tiny.h5" -o "$T/kept.h5" --resume
expect_rc 0 "already finished" -- "$J" relax "$T/p.h5" -o "$T/kept.h5" --resume

# Pictures fail like the rest: one line, the formats that exist, nothing left behind.
expect_rc 2 "pictures are drawn as .png, .pdf or .svg, not '.bmpx'" -- "$J" draw "$T/kept.h5" -o "$T/x.bmpx"
expect_rc 2 "pictures are drawn as" -- "$J" events "$T/kept.h5" --plot "$T/x.gif"
out=$(MPLBACKEND=no-such-backend "$J" draw "$T/kept.h5" -o "$T/x.png" 2>&1)
rc=$?
[ $rc -eq 3 ] && [ "$(wc -l <<<"$out")" -eq 1 ] && grep -q "the plot failed (draw.py exited 1: .*no-such-backend" <<<"$out" &&
  ok || bad "a failing plot script: rc $rc, '$out'"
[ ! -e "$T/x.png" ] && [ ! -e "$T/x.drawing.h5" ] && [ ! -e "$T/x.bmpx" ] && ok || bad "a failed drawing left files behind"

# A running run can be looked at: its file exists from the start (status running), info, events and
# draw say so, and events --follow prints the crossings as they are written until the run ends.
expect_rc 0 "" -- "$J" prepare --N 128 --pressure 1e-4 --seed 3 -o "$T/live_p.h5"
"$J" relax "$T/live_p.h5" --gamma0 1e-4 --t-end 1e7 --checkpoint-interval 0.05 -o "$T/live.h5" >/dev/null 2>&1 &
live=$!
for _ in $(seq 1 100); do [ -e "$T/live.h5" ] && break; sleep 0.05; done
kill -STOP $live
sleep 0.3  # a rename under way completes
expect_rc 0 "a relax file, status running \(still running, or stopped without a trace: last written .*s ago\)" -- \
  "$J" info "$T/live.h5"
expect_rc 0 "status running" -- "$J" events "$T/live.h5"
expect_rc 0 "still running" -- "$J" draw "$T/live.h5" -o "$T/live.png"
timeout 2 "$J" events "$T/live.h5" --follow >"$T/follow1.txt"
[ $? -eq 124 ] && grep -q "^# following .*status running" "$T/follow1.txt" && ok ||
  bad "events --follow on a stopped-but-running run should wait: $(head -2 "$T/follow1.txt")"
"$J" events "$T/live.h5" --follow >"$T/follow.txt" &
follow=$!
kill -CONT $live
wait $live && ok || bad "the followed relaxation failed"
wait $follow && ok || bad "events --follow did not end with the run"
n_follow=$(grep -c '^  [0-9]' "$T/follow.txt")
n_all=$("$J" events "$T/live.h5" --limit 1000000 | grep -c '^  [0-9]')
[ "$n_follow" -eq "$n_all" ] && [ "$n_all" -gt 0 ] && tail -1 "$T/follow.txt" | grep -q "status finished" && ok ||
  bad "events --follow printed $n_follow crossings, the finished file has $n_all: $(tail -1 "$T/follow.txt")"
expect_rc 2 "--follow prints as the run goes" -- "$J" events "$T/live.h5" --follow --plot "$T/e.png"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
