"""jamrheo from Python: jammed soft disks under shear (the Durian bubble model, 2D).

The protocols of the command line as functions, with the same keys (keyword arguments named as
the keys of the protocol files: ``t_end``, ``gamma_dot``), the same defaults, ranges and error
messages (``jamrheo.keys("relax")`` lists them), and results that hold numpy arrays and write the
same HDF5 file the command line writes (``.save(path)``)::

    import jamrheo
    p = jamrheo.prepare(N=256, pressure=1e-3, seed=1)
    print(p.phi, p.z, p.G0)
    r = jamrheo.relax(p, gamma0=1e-6, t_end=1e4)
    r.t, r.G_r, r.n_cc           # numpy arrays, one value per output time
    r.events                     # the contact events, a structured array
    r.save("relax.h5")           # the file `jamrheo relax` writes

Errors raise ``ValueError`` (bad keys or arguments), ``OSError`` (files; ``FileExistsError``
for an output that exists and is kept) and ``jamrheo.ConvergenceError``. A run releases the GIL,
so threads run in parallel. Ctrl-C stops a run as it stops the command line: the output (if one
was given) holds everything computed so far and ``resume=True`` continues it; the
``KeyboardInterrupt`` carries the partial result as ``.result``.

Units: lengths in mean disk diameters, times in tau0, stresses in k0 (docs/model.md).
"""

import json as _json
import os as _os

import numpy as _np

from . import _jamrheo
from ._jamrheo import ConvergenceError, Packing, QuasistaticRun, Run  # noqa: F401

__version__ = _jamrheo.__version__

__all__ = [
    "prepare", "read", "relax", "startup", "reverse", "oscillate", "creep", "quasistatic", "ensemble",
    "analyze", "keys", "Packing", "Run", "QuasistaticRun", "ConvergenceError",
]


def _path(p):
    return "" if p is None else _os.fspath(p)


def _packing(p):
    if p is None or isinstance(p, Packing):
        return p
    return _os.fspath(p)


def keys(protocol):
    """The keys of a protocol ("prepare", "relax", "startup", "reverse", "oscillate", "creep",
    "quasistatic", "analyze"): for each its name, flag, type, default, allowed range, units, help
    and whether a resumed run keeps it (a list of dicts; docs/keys.md is made from the same table)."""
    return _jamrheo.keys(protocol)


def prepare(*, file=None, **keys):
    """A packing at a target pressure (keys of ``jamrheo.keys("prepare")``: N, pressure, seed,
    alpha, ...), from a protocol file ``file`` with the keywords over it. Returns a Packing; its
    ``save(path)`` writes the file ``jamrheo prepare`` writes."""
    return _jamrheo.prepare(_path(file), keys)


def read(path):
    """Any file jamrheo writes: a packing (Packing; also jamrheo's text and LAMMPS data, by the
    file's name, checked as `jamrheo import` checks them), a run of the dynamics (Run), a
    quasistatic run (QuasistaticRun); other kinds (an oscillation sweep's table, an analysis, a drawing's
    data) as a dict of their attributes and datasets, read with h5py."""
    path = _os.fspath(path)
    obj = _jamrheo.read(path)
    if obj is not None:
        return obj
    import h5py  # Debian's python3-h5py, installed by scripts/setup.sh

    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, item):
            if isinstance(item, h5py.Dataset):
                out[name] = item[()]
            if item.attrs:
                out.setdefault("@" + name, {}).update({k: item.attrs[k] for k in item.attrs})
        out["@/"] = {k: f.attrs[k] for k in f.attrs}
        f.visititems(visit)
    return out


def _dynamics(protocol, packing, output, file, resume, overwrite, progress, keys):
    return _jamrheo.dynamics(protocol, _packing(packing), _path(output), _path(file), bool(resume), bool(overwrite),
                             progress, keys)


def relax(packing=None, *, output=None, file=None, resume=False, overwrite=False, progress=None, **keys):
    """Stress relaxation after a step strain gamma0 (keys of ``jamrheo.keys("relax")``).

    packing: a Packing or a packing file; output: the run's file, written as the run goes on
    (checkpoints) and at its end, or None to keep the run in memory only; resume: continue the
    interrupted run in ``output`` (the keywords override its keys as the flags of ``--resume``
    do); progress: called about once a second with a dict (t, events, steps, wall)."""
    return _dynamics("relax", packing, output, file, resume, overwrite, progress, keys)


def startup(packing=None, *, output=None, file=None, resume=False, overwrite=False, progress=None, **keys):
    """Flow start-up at a constant strain rate gamma_dot (keys of ``jamrheo.keys("startup")``);
    the arguments as for relax."""
    return _dynamics("startup", packing, output, file, resume, overwrite, progress, keys)


def reverse(packing=None, *, output=None, file=None, resume=False, overwrite=False, progress=None, **keys):
    """Shear reversal: start-up to gamma_reverse, then back (keys of ``jamrheo.keys("reverse")``);
    the arguments as for relax."""
    return _dynamics("reverse", packing, output, file, resume, overwrite, progress, keys)


def creep(packing=None, *, output=None, file=None, resume=False, overwrite=False, progress=None, **keys):
    """Creep under a constant shear stress (keys of ``jamrheo.keys("creep")``); the arguments as
    for relax."""
    return _dynamics("creep", packing, output, file, resume, overwrite, progress, keys)


def oscillate(packing, *, output=None, file=None, resume=False, overwrite=False, linear=False, progress=None, **keys):
    """Oscillatory shear at omega and gamma0 (keys of ``jamrheo.keys("oscillate")``). One point
    returns a Run (its cycles in ``.cycles``); a sweep (omega_max or gamma0_max), which writes a
    file per point and needs ``output``, returns a dict of numpy arrays, one value per point
    (omega, gamma0, G_storage, G_loss of the last cycle and of the linearised dynamics, I3, n_cc),
    and the points' files. linear: G*(omega) of the linearised dynamics alone."""
    return _jamrheo.oscillate(_packing(packing), _path(output), _path(file), bool(resume), bool(overwrite),
                              bool(linear), progress, keys)


def quasistatic(packing, *, output=None, file=None, overwrite=False, progress=None, **keys):
    """Quasistatic shear: strain steps, each followed by re-minimisation (keys of
    ``jamrheo.keys("quasistatic")``). Returns a QuasistaticRun; progress is called about once a
    second with a dict (gamma, steps, wall)."""
    return _jamrheo.quasistatic(_packing(packing), _path(output), _path(file), bool(overwrite), progress, keys)


def ensemble(study, output, *, workers=0, retry_failed=True, dry_run=False, progress=None):
    """Every sample of a study file (TOML) in the study folder ``output``, over ``workers`` local
    processes (0: all cores), as ``jamrheo ensemble``; a rerun skips finished samples. Returns the
    command's exit code: 0 when every sample finished, 6 when some failed (their markers say why).
    progress: called with each progress line and the closing summary (and a dry run's plan);
    without it they go to stderr (a dry run's plan to stdout). Ctrl-C stops it with
    KeyboardInterrupt, the finished samples kept."""
    return _jamrheo.ensemble(_os.fspath(study), _os.fspath(output), int(workers), bool(retry_failed), bool(dry_run),
                             progress)


class Analysis(dict):
    """The exponents of a study's analysis by their stable ids (the ids of exponents.json: mu,
    lambda, theta_fit, ...), each a dict (value, se, systematic, ci_low, ci_high, primary, paper,
    estimator, ...); ``.report`` is the Markdown report, ``.folder`` where the files are."""


def analyze(study_dir, *, output=None, overwrite=False, plots=False, **keys):
    """The analysis of a study folder (keys of ``jamrheo.keys("analyze")``), written as
    ``jamrheo analyze`` writes it (analysis.h5, report.md, exponents.json; with plots, the
    figures). Returns an Analysis."""
    r = _jamrheo.analyze(_os.fspath(study_dir), _path(output), bool(overwrite), bool(plots), keys)
    with open(r["exponents_json"]) as f:
        doc = _json.load(f)
    a = Analysis({x["id"]: x for x in doc["exponents"]})
    a.study, a.packings = doc["study"], doc["packings"]
    a.report, a.folder = r["report"], r["folder"]
    a.files = {k: r[k] for k in ("h5", "report_md", "exponents_json")}
    return a


def _table(columns):
    names = list(columns)
    if not names:
        return _np.zeros(0)
    return _np.rec.fromarrays([columns[n] for n in names], names=names)


def _datasets_as_attributes(cls, table, what):
    """r.<name> for each dataset of table(r) (the datasets of the object's file, by name)."""
    def getattr_(self, name):
        s = table(self)
        if name in s:
            return s[name]
        raise AttributeError(f"{what(self)} has no '{name}' (its datasets: {', '.join(s)})")
    cls.__getattr__ = getattr_


# The datasets of a run as attributes (r.t, r.G_r, ...), its events as a structured array (the
# count of events at each output is r.samples["events"]).
_datasets_as_attributes(Run, lambda r: r._samples(), lambda r: f"a {r.schema} run")
Run.samples = property(lambda self: self._samples(), doc="the per-output datasets of the run's file, by name")
Run.events = property(lambda self: _table(self._events()), doc="the contact events (structured array)")
Run.cycles = property(lambda self: self._cycles(), doc="an oscillation's cycles: G', G'', I3, ... per cycle")
Run.__repr__ = lambda self: (f"<jamrheo.Run {self.schema}: N = {self.N}, {len(self.samples['t'])} outputs, "
                             f"{len(self.events)} events, status {self.status}>")

_datasets_as_attributes(QuasistaticRun, lambda q: q._steps(), lambda q: "a quasistatic run")
QuasistaticRun.steps = property(lambda self: self._steps(), doc="the per-strain datasets of the run's file, by name")
QuasistaticRun.changes = property(lambda self: _table(self._changes()),
                                  doc="the contact changes step by step (structured array: step, gamma, i, j, kind)")
QuasistaticRun.__repr__ = lambda self: (f"<jamrheo.QuasistaticRun: N = {self.N}, {len(self.steps['gamma'])} strains, "
                                        f"status {self.status}>")
Packing.__repr__ = lambda self: (f"<jamrheo.Packing N = {self.N}, box {self.box[0]:.6g} x {self.box[1]:.6g}, "
                                 f"alpha = {self.alpha:g}, from {self.source}>")
