#!/usr/bin/python3
"""Compare the per-sample results of two study folders, dataset by dataset and bit for bit.

Usage: compare_study.py DIR_A DIR_B
Wall-clock figures (names holding 'wall' or 'seconds'), the command line and the creation date
are left out; everything else, every dataset and attribute of every sample file, must be equal.
Exit 0 when equal, 1 with the differences listed otherwise.
"""
import os
import sys

import h5py
import numpy as np

SKIP = ("wall", "seconds", "argv", "created", "written")


def skipped(name):
    base = name.rsplit("/", 1)[-1]
    return any(s in base for s in SKIP)


def items(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if skipped(name):
                return
            if isinstance(obj, h5py.Dataset):
                out["D " + name] = obj[()]
            for k, v in obj.attrs.items():
                if not skipped(k):
                    out["A " + name + "@" + k] = v
        f.visititems(visit)
        for k, v in f.attrs.items():
            if not skipped(k):
                out["A /@" + k] = v
    return out


def equal(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return np.array_equal(a, b, equal_nan=True)
    return np.array_equal(a, b)


def main():
    a_dir, b_dir = sys.argv[1], sys.argv[2]
    problems, files = [], 0
    for root, _, names in os.walk(a_dir):
        for n in sorted(names):
            if not n.endswith(".h5"):
                continue
            rel = os.path.relpath(os.path.join(root, n), a_dir)
            other = os.path.join(b_dir, rel)
            if not os.path.exists(other):
                problems.append(f"{rel}: missing in {b_dir}")
                continue
            files += 1
            ia, ib = items(os.path.join(a_dir, rel)), items(other)
            for k in sorted(set(ia) | set(ib)):
                if k not in ia or k not in ib:
                    problems.append(f"{rel}: {k} only in one")
                elif not equal(ia[k], ib[k]):
                    problems.append(f"{rel}: {k} differs")
    for p in problems[:50]:
        print(p)
    print(f"compared {files} files: {len(problems)} differences")
    sys.exit(1 if problems or files == 0 else 0)


if __name__ == "__main__":
    main()
