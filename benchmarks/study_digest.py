#!/usr/bin/python3
"""A study's finished samples in one small HDF5 file, and back.

    study_digest.py pack STUDY_FOLDER DIGEST.h5 [DIGEST.h5 ...]
    study_digest.py unpack DIGEST.h5 [DIGEST.h5 ...] STUDY_FOLDER

pack writes, for every sample with a `done` marker that no digest named after the output already
holds, what `jamrheo analyze` reads of it: the marker itself, the packing's /summary attributes,
the relaxation's G_r(t) and status, the quasistatic shear's gamma, sigma_xy - sigma(0), n_cc,
n_make, n_break and first_change_gamma, each start-up's gamma, t, G_r and status, and each further
amplitude's relaxation (relax_g0_*.h5) t, G_r and status (oscillation and creep samples are
refused: their files are not digested). The first digest named is the one written;
the others are earlier parts, whose samples it leaves out, so that each part holds only what was
new when it was made.

unpack writes those back as a study folder (study.toml, and per sample its marker and slim
packing.h5, relax.h5, relax_g0_*.h5, quasistatic.h5, startup_g*.h5) that `jamrheo analyze` reads like the original and that
`jamrheo ensemble` resumes: it skips every sample with a marker and runs the rest. Numbers are
copied bit for bit (float64). The slim files hold no configurations, so that nothing that needs
one (relaxation frames, `jamrheo info`) can be drawn from them. Needs Debian's h5py.
"""
import os
import sys

import h5py
import numpy as np

FORMAT = "jamrheo/study-digest"
VERSION = 3  # 2 added the start-ups, 3 the further amplitudes; older digests read as ones without
RELAX = ["t", "G_r"]
QUASISTATIC = ["gamma", "dsigma_xy", "n_cc", "n_make", "n_break"]
STARTUP = ["gamma", "t", "G_r"]
SUMMARY = ["G0", "p", "z", "delta_z", "phi", "n_rattlers"]
TEXT = ("name", "marker", "relax_status", "qs_status", "su_file", "su_status", "am_file", "am_status")


def fail(msg):
    sys.exit(f"study_digest.py: {msg}")


def samples_done(folder):
    out = []
    for cond in sorted(os.listdir(folder)):
        cdir = os.path.join(folder, cond)
        if not os.path.isdir(cdir):
            continue
        for s in sorted(os.listdir(cdir)):
            if os.path.exists(os.path.join(cdir, s, "done")):
                out.append(f"{cond}/{s}")
    return out


STR = h5py.string_dtype()


def read_digest(path):
    """The digest's columns as a dict of numpy arrays (and its study text)."""
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT or int(f.attrs.get("version", -1)) not in (1, 2, VERSION):
            fail(f"{path}: not a {FORMAT} file of version 1 to {VERSION}")
        cols = {k: f[k][()] for k in f.keys()}
        if "su_file" not in cols:  # version 1: no start-ups
            cols.update(su_sample=np.zeros(0, np.int64), su_file=[], su_status=[])
            cols.update({f"su_{k}": np.zeros(0) for k in STARTUP})
            cols.update({f"su_{k}_offset": np.zeros(1, np.int64) for k in STARTUP})
        if "am_file" not in cols:  # versions 1 and 2: no further amplitudes
            cols.update(am_sample=np.zeros(0, np.int64), am_file=[], am_status=[])
            cols.update({f"am_{k}": np.zeros(0) for k in RELAX})
            cols.update({f"am_{k}_offset": np.zeros(1, np.int64) for k in RELAX})
        for k in TEXT:
            cols[k] = [x.decode() if isinstance(x, bytes) else x for x in cols[k]]
        return f.attrs["study_text"], cols


def ragged(cols, key, k):
    off = cols[key + "_offset"]
    return cols[key][off[k]:off[k + 1]]


def pack(folder, out, earlier):
    study = os.path.join(folder, "study.toml")
    if not os.path.exists(study):
        fail(f"{folder}: not a study folder (no study.toml)")
    text = open(study).read()
    skip = set()
    for p in earlier:
        t, cols = read_digest(p)
        if t != text:
            fail(f"{p}: digests another study than {study}")
        skip.update(cols["name"])
    todo = [s for s in samples_done(folder) if s not in skip]
    c = {k: [] for k in ["name", "marker", "N", "relax_status", "qs_status", "qs_first_change_gamma"]}
    c.update({"summary_" + a: [] for a in SUMMARY})
    series = {("relax", k): [] for k in RELAX}
    series.update({("qs", k): [] for k in QUASISTATIC})
    series.update({("su", k): [] for k in STARTUP})
    series.update({("am", k): [] for k in RELAX})
    su = {"su_sample": [], "su_file": [], "su_status": [], "am_sample": [], "am_file": [], "am_status": []}
    for key in todo:
        d = os.path.join(folder, key)
        names = set(os.listdir(d))
        startups = sorted(n for n in names if n.startswith("startup_g") and n.endswith(".h5"))
        amplitudes = sorted(n for n in names if n.startswith("relax_g0_") and n.endswith(".h5"))
        extra = names - {"done", "log.txt", "packing.h5", "relax.h5", "quasistatic.h5"} - set(startups) - set(amplitudes)
        if extra:
            fail(f"{d}: holds {sorted(extra)}, which this digest does not carry")
        c["name"].append(key)
        c["marker"].append(open(os.path.join(d, "done")).read())
        with h5py.File(os.path.join(d, "packing.h5"), "r") as p:
            for a in SUMMARY:
                c["summary_" + a].append(p["summary"].attrs[a])
            c["N"].append(p["packing"].attrs["N"])
        has_r, has_q = "relax.h5" in names, "quasistatic.h5" in names
        with h5py.File(os.path.join(d, "relax.h5"), "r") if has_r else _none() as r:
            for k in RELAX:
                series[("relax", k)].append(r["relax"][k][()] if has_r else np.zeros(0))
            c["relax_status"].append(r["relax"].attrs["status"] if has_r else "")
        with h5py.File(os.path.join(d, "quasistatic.h5"), "r") if has_q else _none() as q:
            for k in QUASISTATIC:
                series[("qs", k)].append(q["quasistatic"][k][()] if has_q else np.zeros(0))
            c["qs_status"].append(q["quasistatic"].attrs["status"] if has_q else "")
            c["qs_first_change_gamma"].append(q["quasistatic"].attrs["first_change_gamma"] if has_q else np.nan)
        for fn in startups:
            with h5py.File(os.path.join(d, fn), "r") as u:
                for k in STARTUP:
                    series[("su", k)].append(u["startup"][k][()])
                su["su_status"].append(u["startup"].attrs["status"])
            su["su_sample"].append(len(c["name"]) - 1)
            su["su_file"].append(fn)
        for fn in amplitudes:
            with h5py.File(os.path.join(d, fn), "r") as u:
                for k in RELAX:
                    series[("am", k)].append(u["relax"][k][()])
                su["am_status"].append(u["relax"].attrs["status"])
            su["am_sample"].append(len(c["name"]) - 1)
            su["am_file"].append(fn)
    tmp = out + ".part"
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["version"] = VERSION
        f.attrs["study_text"] = text
        z = dict(compression="gzip", compression_opts=9, shuffle=True)
        for k, v in {**c, **su}.items():
            if k in TEXT:
                f.create_dataset(k, data=np.array(v, dtype=object), dtype=STR, **z)
            else:
                f.create_dataset(k, data=np.array(v, dtype=np.int64 if k in ("N", "su_sample", "am_sample") else np.float64), **z)
        for (proto, k), arrs in series.items():
            name = f"{proto}_{k}"
            off = np.cumsum([0] + [len(a) for a in arrs]).astype(np.int64)
            data = np.concatenate(arrs) if arrs else np.zeros(0)
            if proto == "qs" and k in ("n_make", "n_break"):
                data = data.astype(np.int64)
            f.create_dataset(name, data=data, **z)
            f.create_dataset(name + "_offset", data=off, **z)
    os.replace(tmp, out)
    print(
        f"{out}: {len(todo)} samples with {len(su['su_file'])} start-ups ({len(skip)} in earlier parts, "
        f"{len(samples_done(folder))} done in {folder})"
    )


class _none:
    def __enter__(self):
        return None

    def __exit__(self, *a):
        return False


def unpack(digests, folder):
    text, parts = None, []
    for p in digests:
        t, cols = read_digest(p)
        if text is not None and t != text:
            fail(f"{p}: digests another study than {digests[0]}")
        text = t
        parts.append(cols)
    os.makedirs(folder, exist_ok=True)
    study = os.path.join(folder, "study.toml")
    if os.path.exists(study) and open(study).read() != text:
        fail(f"{study}: another study than the digests'")
    if not os.path.exists(study):
        open(study, "w").write(text)
    n = 0
    for cols in parts:
        runs = {}  # sample index -> its start-up runs' indices
        for r, k in enumerate(cols["su_sample"]):
            runs.setdefault(int(k), []).append(r)
        amps = {}  # sample index -> its further amplitudes' indices
        for r, k in enumerate(cols.get("am_sample", [])):
            amps.setdefault(int(k), []).append(r)
        for k, name in enumerate(cols["name"]):
            d = os.path.join(folder, name)
            if os.path.exists(os.path.join(d, "done")):
                continue
            os.makedirs(d, exist_ok=True)
            for fn in os.listdir(d):
                if fn in ("packing.h5", "relax.h5", "quasistatic.h5", "failed") or fn.startswith(("startup_g", "relax_g0_")):
                    os.remove(os.path.join(d, fn))
            with h5py.File(os.path.join(d, "packing.h5"), "w") as o:
                o.attrs["schema"] = "jamrheo/packing-digest"
                o.create_group("packing").attrs["N"] = cols["N"][k]
                g = o.create_group("summary")
                for a in SUMMARY:
                    g.attrs[a] = cols["summary_" + a][k]
            if cols["relax_status"][k]:
                with h5py.File(os.path.join(d, "relax.h5"), "w") as o:
                    o.attrs["schema"] = "jamrheo/relax-digest"
                    g = o.create_group("relax")
                    for key in RELAX:
                        g.create_dataset(key, data=ragged(cols, "relax_" + key, k))
                    g.attrs["status"] = cols["relax_status"][k]
            if cols["qs_status"][k]:
                with h5py.File(os.path.join(d, "quasistatic.h5"), "w") as o:
                    o.attrs["schema"] = "jamrheo/quasistatic-digest"
                    o.create_group("packing").attrs["N"] = cols["N"][k]
                    g = o.create_group("quasistatic")
                    for key in QUASISTATIC:
                        g.create_dataset(key, data=ragged(cols, "qs_" + key, k))
                    g.attrs["first_change_gamma"] = cols["qs_first_change_gamma"][k]
                    g.attrs["status"] = cols["qs_status"][k]
            for r in runs.get(k, []):
                with h5py.File(os.path.join(d, cols["su_file"][r]), "w") as o:
                    o.attrs["schema"] = "jamrheo/startup-digest"
                    g = o.create_group("startup")
                    for key in STARTUP:
                        g.create_dataset(key, data=ragged(cols, "su_" + key, r))
                    g.attrs["status"] = cols["su_status"][r]
            for r in amps.get(k, []):
                with h5py.File(os.path.join(d, cols["am_file"][r]), "w") as o:
                    o.attrs["schema"] = "jamrheo/relax-digest"
                    g = o.create_group("relax")
                    for key in RELAX:
                        g.create_dataset(key, data=ragged(cols, "am_" + key, r))
                    g.attrs["status"] = cols["am_status"][r]
            # The marker last: a sample counts as done only once its files are whole.
            open(os.path.join(d, "done"), "w").write(cols["marker"][k])
            n += 1
    print(f"{folder}: {n} samples unpacked from {len(digests)} digest(s)")


def main(argv):
    if len(argv) >= 3 and argv[0] == "pack":
        out = argv[2]
        pack(argv[1], out, [p for p in argv[3:] if os.path.abspath(p) != os.path.abspath(out)])
    elif len(argv) >= 3 and argv[0] == "unpack":
        unpack(argv[1:-1], argv[-1])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
