#!/usr/bin/python3
"""The layers of jamrheo, bottom to top: each may include only itself and the layers below it.
Fails (exit 1) naming every include that reaches up, and prints the include counts between layers.

    /usr/bin/python3 tests/layers/check_layers.py [repository root]
"""
import glob
import os
import re
import sys

# core (types, errors) at the bottom; geometry: the Lees-Edwards box and the State it holds.
LAYERS = [("core",), ("geometry",), ("neighbor",), ("physics",), ("minimize",), ("integrate",), ("protocol",),
          ("analysis",), ("io",), ("runner",), ("cli",)]
RANK = {name: k for k, names in enumerate(LAYERS) for name in names}


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    files = glob.glob(os.path.join(root, "src", "*", "**", "*.[ch]pp"), recursive=True) + glob.glob(
        os.path.join(root, "include", "jamrheo", "*", "**", "*.hpp"), recursive=True)
    bad, counts = [], {}
    for f in sorted(files):
        rel = os.path.relpath(f, root)
        parts = rel.split(os.sep)
        layer = parts[1] if parts[0] == "src" else parts[2]
        if layer not in RANK:
            bad.append(f"{rel}: layer '{layer}' is not in the list of layers")
            continue
        with open(f) as fh:
            for m in re.finditer(r'#include "jamrheo/(\w+)/', fh.read()):
                target = m.group(1)
                if target not in RANK:
                    bad.append(f"{rel}: includes jamrheo/{target}/, not a layer")
                    continue
                counts[(layer, target)] = counts.get((layer, target), 0) + 1
                if RANK[target] > RANK[layer]:
                    bad.append(f"{rel}: {layer} includes jamrheo/{target}/, a higher layer")
    for (a, b), n in sorted(counts.items(), key=lambda x: (RANK[x[0][0]], RANK[x[0][1]])):
        if a != b:
            print(f"{a:>10} -> {b:<10} {n}")
    for b in bad:
        print("FAIL", b)
    print(f"{len(files)} files, {len(bad)} includes against the layering")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
