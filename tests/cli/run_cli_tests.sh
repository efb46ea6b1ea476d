#!/usr/bin/env bash
# End-to-end checks of the command line: the subcommands work together, bad input gives one
# clear line and the documented exit code, and nothing is left under an output name on failure.
set -u
J="$1"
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
expect_rc 0 "prepared" -- "$J" prepare "$here/protocols/prepare.toml" --set N=64 --pressure 1e-2 -o "$T/p.h5"
expect_rc 0 "G0 \(Hessian\)" -- "$J" info "$T/p.h5"
expect_rc 0 "relative difference" -- "$J" modulus "$T/p.h5" --dgamma 1e-8
expect_rc 0 "wrote 64" -- "$J" export "$T/p.h5" -o "$T/p.txt"
expect_rc 0 "imported 64" -- "$J" import "$T/p.txt" -o "$T/q.h5"
a=$("$J" info "$T/p.h5" | grep -E "pressure p|packing fraction|energy")
b=$("$J" info "$T/q.h5" | grep -E "pressure p|packing fraction|energy")
[ "$a" = "$b" ] && ok || bad "export/import changed the packing: '$a' vs '$b'"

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

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
