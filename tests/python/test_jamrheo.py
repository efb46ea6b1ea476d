"""The Python module against the command line: the same files, keys, errors, interrupts.

Run by ctest (label python) as /usr/bin/python3 -m pytest tests/python, with PYTHONPATH=<build>/python
and JAMRHEO_CLI the jamrheo executable of the same build.
"""
import json
import os
import signal
import subprocess
import threading
import time

import h5py
import numpy as np
import pytest

import jamrheo

CLI = os.environ.get("JAMRHEO_CLI", "jamrheo")

# Provenance that differs between any two runs: when and how a file was made, and wall times.
VOLATILE = {"argv", "created", "written", "seconds", "wall", "wall_seconds", "setup_seconds", "solve_seconds"}


def cli(*args, cwd):
    r = subprocess.run([CLI, *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def contents(path):
    """Every attribute and dataset of an HDF5 file but the volatile ones, by path."""
    out = {}
    with h5py.File(path, "r") as f:
        def attrs(name, obj):
            for k, v in obj.attrs.items():
                if k not in VOLATILE:
                    out[f"{name}@{k}"] = v

        def visit(name, obj):
            attrs(name, obj)
            if isinstance(obj, h5py.Dataset) and name.split("/")[-1] not in VOLATILE:
                out[name] = obj[()]

        attrs("/", f)
        f.visititems(visit)
    return out


def assert_same_file(a, b):
    ca, cb = contents(a), contents(b)
    assert sorted(ca) == sorted(cb)
    for k in ca:
        x, y = np.asarray(ca[k]), np.asarray(cb[k])
        assert x.shape == y.shape, k
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), k
        else:
            assert np.array_equal(x, y), k


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    d = tmp_path_factory.mktemp("py")
    cli("prepare", "--N", 64, "--pressure", "1e-3", "--seed", 1, "-o", "p.h5", cwd=d)
    return d


@pytest.fixture(scope="module")
def packing():
    return jamrheo.prepare(N=64, pressure=1e-3, seed=1)


def test_prepare_is_the_cli_file(work, packing):
    packing.save(work / "py_p.h5")
    assert_same_file(work / "p.h5", work / "py_p.h5")
    assert packing.N == 64 and packing.seed == 1 and packing.alpha == 2.0
    assert packing.positions.shape == (64, 2) and packing.radii.shape == (64,)
    assert packing.rattlers.dtype == bool and packing.rattlers.sum() == packing.n_rattlers
    # The observables agree with the file's summary.
    s = jamrheo.read(work / "p.h5").summary
    for key in ("p", "phi", "z", "delta_z", "energy", "G0", "G_affine"):
        assert getattr(packing, key) == s[key], key


def test_packing_observables(packing):
    c = packing.contacts
    assert c.ndim == 2 and c.shape[1] == 2 and np.all(c[:, 0] < c[:, 1])
    # z counts the contacts between non-rattlers.
    backbone = ~packing.rattlers
    inner = backbone[c[:, 0]] & backbone[c[:, 1]]
    assert packing.z == pytest.approx(2 * inner.sum() / backbone.sum(), rel=1e-15)
    assert packing.delta_z == pytest.approx(packing.z - 4, rel=1e-15)
    m = packing.moduli()
    assert m["G0_hessian"] == packing.G0
    assert m["G0_step"] == pytest.approx(packing.G0, rel=1e-5)
    with pytest.raises(ValueError, match="dgamma"):
        packing.moduli(dgamma=0.0)


def test_read_every_kind(work, packing):
    p = jamrheo.read(work / "p.h5")
    assert isinstance(p, jamrheo.Packing)
    assert np.array_equal(p.positions, packing.positions)
    cli("oscillate", "p.h5", "--omega", 1e-1, "--omega-max", 1, "--omegas-per-decade", 1, "--linear", "-o",
        "sweep.h5", cwd=work)
    sweep = jamrheo.read(work / "sweep.h5")
    assert sweep["@/"]["schema"] == "jamrheo/oscillate-sweep"
    with pytest.raises(OSError, match="no-such.h5"):
        jamrheo.read(work / "no-such.h5")
    # The exchange formats, as `jamrheo import` reads them.
    for ext in ("txt", "data"):
        cli("export", "p.h5", "-o", f"p.{ext}", cwd=work)
        cli("import", f"p.{ext}", "-o", f"imported_{ext}.h5", cwd=work)
        mine, theirs = jamrheo.read(work / f"p.{ext}"), jamrheo.read(work / f"imported_{ext}.h5")
        assert np.array_equal(mine.positions, theirs.positions) and np.array_equal(mine.radii, theirs.radii), ext
    cli("export", "p.h5", "-o", "p.xyz", cwd=work)
    with pytest.raises(ValueError, match="extended XYZ is written for viewers and not read back"):
        jamrheo.read(work / "p.xyz")
    (work / "broken.txt").write_text("# box 1 1 0\n0 0\n")
    with pytest.raises(OSError, match="broken.txt:2: expected three numbers"):
        jamrheo.read(work / "broken.txt")


def test_extended_xyz_opens_in_ase(work, packing):
    """Opt-in: ASE (Debian's python3-ase) reads the exported frames, sizes in the tags."""
    ase_io = pytest.importorskip("ase.io")
    cli("export", "p.h5", "-o", "p_ase.xyz", cwd=work)
    atoms = ase_io.read(work / "p_ase.xyz")
    assert len(atoms) == packing.N and set(atoms.get_chemical_symbols()) == {"X"}
    assert np.array_equal(atoms.positions[:, :2], packing.positions) and np.all(atoms.positions[:, 2] == 0)
    assert np.array_equal(atoms.arrays["radius"], packing.radii)
    sizes = np.unique(packing.radii)
    assert np.array_equal(atoms.get_tags(), np.searchsorted(sizes, packing.radii) + 1)
    assert list(atoms.pbc) == [True, True, False]
    assert atoms.cell[0, 0] == packing.box[0] and atoms.cell[1, 1] == packing.box[1]


def test_oscillation_sweep(work, packing):
    keys = dict(omega=0.1, omega_max=1.0, omegas_per_decade=1, gamma0=1e-6, cycles=2)
    with pytest.raises(ValueError, match="give it an output"):
        jamrheo.oscillate(packing, **keys)
    s = jamrheo.oscillate(packing, output=work / "py_sweep.h5", **keys)
    cli("oscillate", "p.h5", "--omega", 0.1, "--omega-max", 1, "--omegas-per-decade", 1, "--gamma0", "1e-6",
        "--cycles", 2, "-o", "cli_sweep.h5", cwd=work)
    assert list(s["omega"]) == [0.1, 1.0] and len(s["files"]) == 2
    assert np.all(s["G_storage"] > 0) and np.all(np.isfinite(s["G_loss_linear"]))
    for mine, theirs in zip(s["files"], sorted((work / "cli_sweep").glob("*.h5"))):
        assert_same_file(theirs, mine)
    with h5py.File(work / "py_sweep.h5") as a, h5py.File(work / "cli_sweep.h5") as b:
        assert a.attrs["schema"] == b.attrs["schema"]
    lin = jamrheo.oscillate(packing, output=work / "py_linear.h5", linear=True, omega=0.1, omega_max=1.0)
    assert np.all(np.isnan(lin["G_storage"])) and np.all(lin["G_storage_linear"] > 0)


@pytest.mark.parametrize("protocol, keys, flags", [
    ("relax", dict(gamma0=1e-6, t_end=1e3), ["--gamma0", "1e-6", "--t-end", "1e3"]),
    ("startup", dict(gamma_dot=1e-3, gamma_max=1e-2), ["--gamma-dot", "1e-3", "--gamma-max", "1e-2"]),
    ("reverse", dict(gamma_dot=1e-3, gamma_reverse=1e-3, gamma_end=0.0),
     ["--gamma-dot", "1e-3", "--gamma-reverse", "1e-3", "--gamma-end", "0"]),
    ("creep", dict(sigma=1e-6, t_end=1e2), ["--sigma", "1e-6", "--t-end", "1e2"]),
    ("oscillate", dict(omega=0.1, gamma0=1e-6, cycles=2), ["--omega", "0.1", "--gamma0", "1e-6", "--cycles", "2"]),
])
def test_runs_are_the_cli_files(work, packing, protocol, keys, flags):
    cli(protocol, "p.h5", *flags, "-o", f"cli_{protocol}.h5", cwd=work)
    fn = getattr(jamrheo, protocol)
    # From the packing in memory, saved afterwards ...
    r = fn(packing, **keys)
    r.save(work / f"py_{protocol}.h5")
    assert_same_file(work / f"cli_{protocol}.h5", work / f"py_{protocol}.h5")
    # ... and from the packing file, with the output written as it goes.
    r2 = fn(work / "p.h5", output=work / f"py2_{protocol}.h5", **keys)
    assert_same_file(work / f"cli_{protocol}.h5", work / f"py2_{protocol}.h5")
    assert r.status == "finished" and r.schema == f"jamrheo/{ {'reverse': 'reversal'}.get(protocol, protocol)}"
    with h5py.File(work / f"cli_{protocol}.h5", "r") as f:
        g = f[r.schema.split("/")[1]]
        assert np.array_equal(r.t, g["t"][()]) and np.array_equal(r2.n_cc, g["n_cc"][()])
        assert len(r.events) == f["events/t"].shape[0]
        if len(r.events):
            assert np.array_equal(r.events["i"], f["events/i"][()])
    # read() gives the same run back.
    back = jamrheo.read(work / f"cli_{protocol}.h5")
    assert np.array_equal(back.G_r, r.G_r) and back.protocol == r.protocol
    with h5py.File(work / f"cli_{protocol}.h5", "r") as f:
        # The solver's counters are the file's /solver attributes, by the same names (times aside).
        solver = {k: v for k, v in f["solver"].attrs.items() if not k.endswith("_seconds")}
        assert solver and {k: back.solver[k] for k in solver} == solver
        # An oscillation's cycles are the datasets of its cycles group, by the same names.
        if protocol == "oscillate":
            cycles = f["oscillate/cycles"]
            assert sorted(r.cycles) == sorted(cycles) and len(r.cycles["G_storage"]) == 2
            for k in cycles:
                if k != "wall":
                    assert np.array_equal(back.cycles[k], cycles[k][()]), k
        else:
            assert r.cycles == {}


def test_quasistatic_is_the_cli_file(work, packing):
    cli("quasistatic", "p.h5", "--gamma-max", "1e-3", "--steps", 20, "-o", "cli_qs.h5", cwd=work)
    q = jamrheo.quasistatic(packing, gamma_max=1e-3, steps=20)
    q.save(work / "py_qs.h5")
    assert_same_file(work / "cli_qs.h5", work / "py_qs.h5")
    back = jamrheo.read(work / "cli_qs.h5")
    assert isinstance(back, jamrheo.QuasistaticRun)
    assert np.array_equal(back.sigma_over_G0_gamma, q.sigma_over_G0_gamma)
    assert np.array_equal(back.changes["kind"], q.changes["kind"])
    back.save(work / "py_qs_again.h5")
    assert_same_file(work / "cli_qs.h5", work / "py_qs_again.h5")


def test_bad_keys_and_arguments(work, packing):
    with pytest.raises(ValueError, match=r"gamma0 = '-1' is out of range; allowed range 1e-12 \.\.\. 0\.5"):
        jamrheo.relax(packing, gamma0=-1)
    with pytest.raises(ValueError, match="t_ned"):
        jamrheo.relax(packing, t_ned=5)
    with pytest.raises(ValueError, match="is not an integer"):
        jamrheo.prepare(N=64.5, pressure=1e-3)
    with pytest.raises(ValueError, match="not true or false"):
        jamrheo.relax(packing, stop_when_relaxed="maybe")
    with pytest.raises(ValueError, match="a list is not a value"):
        jamrheo.relax(packing, gamma0=[1e-6])
    with pytest.raises(ValueError, match="no protocol"):
        jamrheo.keys("shear")
    with pytest.raises(ValueError, match="give the packing"):
        jamrheo.relax()
    # The same message as the command line's.
    r = subprocess.run([CLI, "relax", "p.h5", "--gamma0", "-1", "-o", "x.h5"], cwd=work, capture_output=True, text=True)
    assert r.returncode == 2 and "gamma0 = '-1' is out of range; allowed range 1e-12 ... 0.5" in r.stderr


def test_outputs_are_safe(work, packing):
    packing.save(work / "keep.h5")
    with pytest.raises(FileExistsError, match="exists and is kept"):
        packing.save(work / "keep.h5")
    packing.save(work / "keep.h5", overwrite=True)
    with pytest.raises(ValueError, match="is the input"):
        jamrheo.relax(work / "p.h5", output=work / "p.h5")
    with pytest.raises(FileExistsError):
        jamrheo.relax(work / "p.h5", output=work / "keep.h5")
    assert isinstance(jamrheo.read(work / "p.h5"), jamrheo.Packing)  # untouched


def test_from_arrays(work, packing):
    Lx, Ly = packing.box
    q = jamrheo.Packing.from_arrays(packing.positions, packing.radii, Lx, Ly, packing.strain, packing.alpha)
    assert q.N == packing.N and q.p == packing.p and q.G0 == packing.G0
    # A text export imported by the command line gives the same packing.
    cli("export", "p.h5", "-o", "arrays.txt", cwd=work)
    q.save(work / "arrays.h5")
    cli("import", "arrays.txt", "-o", "imported.h5", cwd=work)
    a, b = jamrheo.read(work / "arrays.h5"), jamrheo.read(work / "imported.h5")
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)
    # Coincident disks (one on top of another) have no contact direction: refused.
    pos = packing.positions.copy()
    pos[5] = pos[3] + 1e-4
    with pytest.raises(ValueError, match="disks 3 and 5 are .* closer than 0.01 of their radius sum"):
        jamrheo.Packing.from_arrays(pos, packing.radii, Lx, Ly)
    with pytest.raises(ValueError, match="radius > 0"):
        jamrheo.Packing.from_arrays(packing.positions, -packing.radii, Lx, Ly)
    with pytest.raises(ValueError, match="N x 2"):
        jamrheo.Packing.from_arrays(packing.positions[:, 0], packing.radii, Lx, Ly)
    with pytest.raises(ValueError, match="Lx > 0"):
        jamrheo.Packing.from_arrays(packing.positions, packing.radii, -1.0, Ly)
    # A loose packing is refused by the protocols, as an imported file is.
    loose = jamrheo.Packing.from_arrays(packing.positions * 3, packing.radii, 3 * Lx, 3 * Ly)
    with pytest.raises(ValueError, match="jammed|no contact"):
        jamrheo.relax(loose)


SLOW = dict(gamma_dot=1e-8, gamma_min=1e-7, gamma_max=1e-2)  # many seconds at N = 256


@pytest.fixture(scope="module")
def big():
    return jamrheo.prepare(N=256, pressure=1e-3, seed=2)


def test_progress_and_interrupt_and_resume(work, big):
    """A KeyboardInterrupt (raised by the progress callback, or a real SIGINT) stops a run as
    SIGINT stops the command line: the file is whole, status interrupted, and resumes."""
    seen = []

    def stop_after_first(info):
        seen.append(info)
        raise KeyboardInterrupt

    out = work / "interrupted.h5"
    with pytest.raises(KeyboardInterrupt) as e:
        jamrheo.startup(big, output=out, progress=stop_after_first, **SLOW)
    assert seen and {"t", "events", "steps", "wall"} <= set(seen[0])
    assert e.value.result.status == "interrupted"
    first = jamrheo.read(out)
    assert first.status == "interrupted" and first.t_reached == e.value.result.t_reached
    # A real SIGINT, while the run holds no GIL.
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt) as e:
        jamrheo.startup(output=out, resume=True)
    assert time.monotonic() - t0 < 30
    second = jamrheo.read(out)
    assert second.status == "interrupted" and second.t_reached > first.t_reached
    with pytest.raises(ValueError, match="gamma_dot"):  # a key that defines the run is kept
        jamrheo.startup(output=out, resume=True, gamma_dot=1e-3)
    # Resumed to the end, with the keys it was started with.
    done = jamrheo.startup(output=out, resume=True, gamma_max=1e-5)
    assert done.status == "finished"
    assert "gamma_dot = 1e-08" in done.protocol and "gamma_max = 1e-05" in done.protocol
    again = jamrheo.startup(output=out, resume=True)
    assert again.already_complete


def test_runs_on_threads_agree_with_serial_runs(big):
    """Two runs on two threads at once give the serial runs' results (the speed-up of the GIL
    release is measured by examples/pressure_scan.py, not asserted here)."""
    keys = dict(gamma0=1e-6, t_end=1e4)
    serial = [jamrheo.relax(big, **keys), jamrheo.relax(big, **keys)]
    results = [None, None]

    def run(k):
        results[k] = jamrheo.relax(big, **keys)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s, r in zip(serial, results):
        assert np.array_equal(s.G_r, r.G_r) and np.array_equal(s.t, r.t)
        assert np.array_equal(s.events["t"], r.events["t"])


STUDY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "two-conditions.toml")


def test_ensemble_and_analyze(work):
    (work / "study.toml").write_text(open(STUDY).read())
    lines = []
    assert jamrheo.ensemble(work / "study.toml", work / "st_py", workers=2, progress=lines.append) == 0
    assert any("4 samples" in x for x in lines) and any("done now" in x for x in lines), lines
    plan = []
    assert jamrheo.ensemble(work / "study.toml", work / "st_dry", dry_run=True, progress=plan.append) == 0
    assert "samples" in "".join(plan) and not (work / "st_dry").exists()
    cli("ensemble", "study.toml", "-o", "st_cli", "--workers", 1, cwd=work)
    here = os.path.dirname(os.path.abspath(__file__))
    cmp = subprocess.run(["/usr/bin/python3", os.path.join(here, "..", "cli", "compare_study.py"),
                          work / "st_cli", work / "st_py"], capture_output=True, text=True)
    assert cmp.returncode == 0 and "0 differences" in cmp.stdout, cmp.stdout + cmp.stderr
    assert jamrheo.ensemble(work / "study.toml", work / "st_py") == 0  # finished samples skipped
    a = jamrheo.analyze(work / "st_py", bootstrap=0)
    with open(a.files["exponents_json"]) as f:
        ids = [x["id"] for x in json.load(f)["exponents"]]
    assert list(a) == ids and "lambda" in a and "mu" in a
    assert a.packings == 4 and a.report.startswith("#")
    with pytest.raises(FileExistsError):
        jamrheo.analyze(work / "st_py")
    with pytest.raises(ValueError, match="bootstrap"):
        jamrheo.analyze(work / "st_py", overwrite=True, bootstrap=-1)
    with pytest.raises(ValueError, match="unknown key"):
        bad = work / "bad.toml"
        bad.write_text("[study]\nN = 16\npressure = 1e-2\n[relax]\nt_ned = 5\n")
        jamrheo.ensemble(bad, work / "st_bad")


def test_keys_are_the_cli_tables(work):
    r = cli("keys", cwd=work)
    table = [json.loads(line) for line in r.stdout.splitlines() if line.strip()]
    for protocol in ("prepare", "relax", "startup", "reverse", "oscillate", "creep", "quasistatic"):
        mine = [(k["key"], k["default"]) for k in jamrheo.keys(protocol)]
        theirs = [(k["key"], k["default"]) for k in table if k["command"] == protocol]
        assert mine == theirs, protocol
