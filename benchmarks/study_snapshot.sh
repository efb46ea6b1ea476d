#!/usr/bin/env bash
# A running (or finished) study's results into the repository: its finished samples as a new
# digest part, and the analysis of all of them (report, analysis file, figures as PNG).
# Usage: benchmarks/study_snapshot.sh STUDY_FOLDER RESULTS_FOLDER [JAMRHEO]
#   RESULTS_FOLDER/digest/part-K.h5   the samples no earlier part holds (benchmarks/study_digest.py)
#   RESULTS_FOLDER/report.md, *.png   `jamrheo analyze` of the snapshot
# The study may go on running: the snapshot takes the samples whose marker exists when it starts.
# To go on with a study elsewhere: study_digest.py unpack RESULTS_FOLDER/digest/part-*.h5 FOLDER,
# then `jamrheo ensemble STUDY -o FOLDER` runs the rest.
set -euo pipefail
study=$1
results=$2
here=$(cd "$(dirname "$0")/.." && pwd)
J=${3:-$here/build/jamrheo}
PY=/usr/bin/python3
snap=$(mktemp -d)
trap 'rm -rf "$snap"' EXIT
# Finished samples only, copied before anything is read: a sample in flight has no marker.
cp "$study/study.toml" "$snap/"
(cd "$study" && find . -mindepth 3 -maxdepth 3 -name done -printf '%h\n') | while read -r d; do
  mkdir -p "$snap/$d" && cp "$study/$d"/* "$snap/$d/"
done
mkdir -p "$results/digest"
shopt -s nullglob
parts=("$results"/digest/part-*.h5)
k=$((${#parts[@]} + 1))
$PY "$here/benchmarks/study_digest.py" pack "$snap" "$results/digest/part-$k.h5" "${parts[@]}"
# The analysis of every sample so far, from the digests alone (what the repository can redo).
$PY "$here/benchmarks/study_digest.py" unpack "$results"/digest/part-*.h5 "$snap/all"
"$J" analyze "$snap/all" -o "$snap/analysis" --overwrite >"$snap/analyze.log"
cp "$snap/analysis/report.md" "$snap/analysis/analysis.h5" "$snap/analysis/exponents.json" "$results/"
cp "$snap/analysis/"*.png "$results/"
tail -n 3 "$snap/analyze.log"
echo "$results: digest part $k, report and figures of $(grep -c . <("$PY" -c "
import h5py, sys
for p in sys.argv[1:]:
    for n in h5py.File(p)['name'][()]: print(n)" "$results"/digest/part-*.h5)) samples"
