#!/usr/bin/env python3
"""
Regenerate the ANDES reference traces in data/reference/andes/.

Usage (from anywhere; paths are resolved relative to the repository root,
which is three levels above this file):

    /work/venv-andes/bin/python data/reference/andes/make_reference.py --vbus events --digits 12
                                                    # all CSVs + convergence check (these two options
                                                    # are also the defaults)
    /work/venv-andes/bin/python data/reference/andes/make_reference.py --systems kundur_full --runs busfault
    /work/venv-andes/bin/python data/reference/andes/make_reference.py --no-check # skip the 2h runs
    /work/venv-andes/bin/python data/reference/andes/make_reference.py --timing   # TDS-only timings (no CSVs)

Requires ANDES (PyPI package ``andes``); written against ANDES 2.0.0.
Everything is deterministic (no random numbers, fixed step sizes).

What it does, per system:
  * for kundur_gencls_ra only: first writes data/reference/andes/kundur_ra.raw,
    a copy of data/networks/psse/kundur/kundur.raw in which the ZSORCE R (ZR)
    field of every generator record is 1.00000E-2 instead of 0.00000E+0, every
    other byte unchanged (see derive_raw());
  * copies the .dyr to a temporary file with ANDES's own event records
    (``Toggle`` / ``Fault`` / ``Alter``) removed, so the only event in a run is
    the one added here;
  * loads the case (PSS/E v32 raw, or MATPOWER .m for IEEE 39) with ANDES's
    default configuration plus the explicit overrides in ``CONFIG_OPTIONS``;
  * runs the power flow, writes powerflow_<system>.csv and _gen.csv;
  * runs TDS for 'flat' (2 s, no event), 'busfault' (bolted 3-phase bus fault
    at t=1.0 s cleared at t=1.0+5/60 s, to 10 s) and 'linetrip' (one line
    opened at t=1.0 s, to 10 s) with fixed step h, and writes
    <system>_<run>.csv sampled every 10 ms;
  * (unless --no-check) re-runs each case with 2h and records the largest
    difference of relative rotor angles between h and 2h in runlog.json.
"""

import argparse
import csv
import datetime
import io
import json
import logging
import os
import platform
import shlex
import sys
import tempfile
import time
from collections import OrderedDict
from pathlib import Path

import numpy as np

import andes
import andes.io.psse

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]

# --------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------
# fault_bus : PSS/E bus number of the bolted fault
# trip      : (from_bus, to_bus, ckt) of the line opened at t = 1 s
# h         : fixed TDS step (s)
SYSTEMS = OrderedDict([
    ('kundur_full', dict(case='data/networks/psse/kundur/kundur.raw',
                         dyr='data/networks/psse/kundur/kundur_full.dyr',
                         fault_bus=10, trip=(7, 8, '1'), h=1 / 9600)),
    # kundur_full with each EXDC2 replaced by a typical SEXS or IEEET1 (the project's own
    # files, data/networks/README.md): the two library exciters no shipped network has.
    ('kundur_sexs', dict(case='data/networks/psse/kundur/kundur.raw',
                         dyr='data/networks/psse/kundur/kundur_sexs.dyr',
                         fault_bus=10, trip=(7, 8, '1'), h=1 / 1200)),
    # h = 1/9600 s as for kundur_full: at 1/1200 s the bus fault's h-against-2h check
    # differed by 0.12 degrees (the exciter-limiter sensitivity of README.md).
    ('kundur_ieeet1', dict(case='data/networks/psse/kundur/kundur.raw',
                           dyr='data/networks/psse/kundur/kundur_ieeet1.dyr',
                           fault_bus=10, trip=(7, 8, '1'), h=1 / 9600)),
    ('kundur_gencls', dict(case='data/networks/psse/kundur/kundur.raw',
                           dyr='data/networks/psse/kundur/kundur_gencls.dyr',
                           fault_bus=10, trip=(7, 8, '1'), h=1 / 1200)),
    # kundur_gencls with a source resistance: every generator's ZSORCE R = 0.01
    # (machine base). `case` is written by derive_raw() from `derive_from`.
    ('kundur_gencls_ra', dict(case='data/reference/andes/kundur_ra.raw',
                              derive_from='data/networks/psse/kundur/kundur.raw',
                              gen_zr='1.00000E-2',
                              dyr='data/networks/psse/kundur/kundur_gencls.dyr',
                              fault_bus=10, trip=(7, 8, '1'), h=1 / 1200)),
    ('ieee14', dict(case='data/networks/psse/ieee14/ieee14.raw',
                    dyr='data/networks/psse/ieee14/ieee14.dyr',
                    fault_bus=4, trip=(1, 2, '1'), h=1 / 1200)),
    ('npcc_full', dict(case='data/networks/psse/npcc/npcc.raw',
                       dyr='data/networks/psse/npcc/npcc_full.dyr',
                       fault_bus=52, trip=(127, 132, '1'), h=1 / 1200)),
    ('wecc_full', dict(case='data/networks/psse/wecc/wecc.raw',
                       dyr='data/networks/psse/wecc/wecc_full.dyr',
                       fault_bus=75, trip=(63, 141, '1'), h=1 / 1200)),
    ('wecc_gencls', dict(case='data/networks/psse/wecc/wecc.raw',
                         dyr='data/networks/psse/wecc/wecc_gencls.dyr',
                         fault_bus=75, trip=(63, 141, '1'), h=1 / 1200)),
    ('ieee39', dict(case='data/networks/matpower/case39.m',
                    dyr='data/networks/psse/ieee39/ieee39.dyr',
                    fault_bus=22, trip=(6, 7, '1'), h=1 / 1200)),
    ('ieee39_full', dict(case='data/networks/matpower/case39.m',
                         dyr='data/networks/psse/ieee39/ieee39_full.dyr',
                         fault_bus=22, trip=(16, 21, '1'), h=1 / 1200)),
])

RUNS = ('flat', 'busfault', 'linetrip')
T_EVENT = 1.0
T_CLEAR = 1.0 + 5 / 60
TF = {'flat': 2.0, 'busfault': 10.0, 'linetrip': 10.0}
FAULT_XF = 1e-4
FAULT_RF = 0.0
SAMPLE_DT = 0.01          # output sampling (s)

# Explicit configuration overrides (everything else: ANDES defaults,
# default_config=True so no ~/.andes/andes.rc is read).
CONFIG_OPTIONS = [
    # loads in TDS: constant impedance at the power-flow voltage
    'PQ.p2p=0', 'PQ.p2i=0', 'PQ.p2z=1',
    'PQ.q2q=0', 'PQ.q2i=0', 'PQ.q2z=1',
    # power flow: loads stay constant-power (no PQ->Z switch outside [vmin, vmax])
    'PQ.pq2z=0',
    # power flow: no PV->PQ switching at Q limits (ANDES default is already 0)
    'PV.pv2pq=0',
    # power flow: tighter than ANDES's default 1e-6 so the TDS starts from an
    # accurate equilibrium (ANDES's TDS init check uses TDS.tol)
    'PFlow.tol=1e-11',
    # TDS: no progress bar
    'TDS.no_tqdm=1',
]
# TDS Newton tolerance (max |increment|); ANDES default 1e-4 is too loose for a
# reference (see README); set in run_tds().
TDS_TOL = 1e-8

# models in a .dyr that are ANDES timed events, not PSS/E dynamic models
EVENT_MODELS = ('Toggle', 'Fault', 'Alter')


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
class ListHandler(logging.Handler):
    """Collects ANDES log records of level WARNING and above."""

    def __init__(self):
        super().__init__(level=logging.WARNING)
        self.records = []

    def emit(self, record):
        try:
            self.records.append(f'{record.levelname}: {record.getMessage()}')
        except Exception:                      # pragma: no cover
            self.records.append(f'{record.levelname}: {record.msg}')


def clean_dyr(src, dst):
    """Copy a .dyr, dropping records of ANDES event models. Returns dropped records."""
    text = Path(src).read_text()
    records = text.split('/')
    kept, dropped = [], []
    tail = records[-1]
    for rec in records[:-1]:
        tokens = rec.split()
        name = tokens[1].strip("'\"") if len(tokens) > 1 else ''
        if name in EVENT_MODELS:
            dropped.append(' '.join(tokens) + ' /')
        else:
            kept.append(rec)
    out = '/'.join(kept) + ('/' if kept else '') + tail
    Path(dst).write_text(out)
    return dropped


def _field_spans(line):
    """(start, end) byte offsets of the comma-separated fields of a raw record (quotes respected)."""
    spans, start, quoted = [], 0, False
    for k, ch in enumerate(line):
        if ch == ord("'"):
            quoted = not quoted
        elif ch == ord(',') and not quoted:
            spans.append((start, k))
            start = k + 1
    spans.append((start, len(line)))
    return spans


def derive_raw(src, dst, zr):
    """Write `dst`: the PSS/E raw `src` with the ZR field (10th field, ZSORCE R) of every
    generator record replaced by the text `zr`, right-aligned in the old field's width.
    Every other byte is kept. Deterministic; the file is rewritten only if its content differs.
    Returns the list of (bus, old ZR text, new ZR text)."""
    data = Path(src).read_bytes()
    lines = data.split(b'\n')
    inside, changed = False, []
    for n, ln in enumerate(lines):
        s = ln.strip().lower()
        if s.startswith(b'0 /') or s.startswith(b'0/'):
            inside = b'begin generator data' in s
            continue
        if not inside or not s:
            continue
        spans = _field_spans(ln)
        a, b = spans[9]
        old = ln[a:b]
        new = zr.encode().rjust(len(old))
        if len(new) != len(old) or float(old) != 0.0:
            raise ValueError(f'unexpected ZR field {old!r} in {src}, line {n + 1}')
        lines[n] = ln[:a] + new + ln[b:]
        changed.append((int(ln[spans[0][0]:spans[0][1]]), old.decode().strip(), new.decode().strip()))
    out = b'\n'.join(lines)
    assert len(out) == len(data)
    diff = [k for k in range(len(data)) if out[k] != data[k]]
    assert len(diff) <= len(changed) * len(zr), diff
    dst = Path(dst)
    if not dst.exists() or dst.read_bytes() != out:
        dst.write_bytes(out)
    return changed


def read_raw_branches(raw_path):
    """(from, to, ckt, status) of the non-transformer branches of a PSS/E v32/33 raw, in file order."""
    lines = Path(raw_path).read_text().splitlines()
    out, inside = [], False
    for ln in lines:
        s = ln.strip()
        if s.startswith('0 /') or s.startswith('0/') or s == '0':
            low = s.lower()
            if 'begin branch data' in low:
                inside = True
                continue
            if inside:
                break
        if inside:
            row = next(csv.reader([ln], quotechar="'", skipinitialspace=True))
            out.append((int(row[0]), abs(int(row[1])), row[2].strip(), int(row[13])))
    return out


def read_m_branches(m_path):
    """(from, to, ckt, status, is_transformer) of a MATPOWER case, in file order; ckt counts parallels."""
    txt = Path(m_path).read_text()
    start = txt.index('mpc.branch')
    body = txt[txt.index('[', start) + 1: txt.index('];', start)]
    out, count = [], {}
    for ln in body.splitlines():
        ln = ln.split('%')[0].strip().rstrip(';')
        if not ln:
            continue
        v = [float(x) for x in ln.split()]
        f, t = int(v[0]), int(v[1])
        key = (min(f, t), max(f, t))
        count[key] = count.get(key, 0) + 1
        is_tf = (v[8] != 0.0) or (v[9] != 0.0)
        out.append((f, t, str(count[key]), int(v[10]), is_tf))
    return out


def clean_id(x):
    """PSS/E machine id as text: quotes/spaces stripped; numeric ids read as floats (1.0) -> '1'."""
    if isinstance(x, (float, np.floating)) and float(x).is_integer():
        return str(int(x))
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return str(x).strip().strip("'\"").strip()


def load_system(name, run=None, log_handler=None):
    """Build an ANDES System for `name` with the event of `run` added. Returns (ss, info)."""
    spec = SYSTEMS[name]
    case = REPO / spec['case']
    info = {}
    if 'derive_from' in spec:
        info['derived_raw'] = dict(src=spec['derive_from'], dst=spec['case'],
                                   gen_zr=derive_raw(REPO / spec['derive_from'], case, spec['gen_zr']))
    tmpdir = tempfile.mkdtemp(prefix='andes_ref_')
    dyr = Path(tmpdir) / (Path(spec['dyr']).stem + '_noevents.dyr')
    dropped = clean_dyr(REPO / spec['dyr'], dyr)
    info['dropped_dyr_records'] = dropped

    kwargs = dict(setup=False, no_output=True, default_config=True,
                  config_option=list(CONFIG_OPTIONS))
    if case.suffix == '.m':
        # ANDES's MATPOWER reader leaves StaticGen.subidx empty, so the dyr
        # records (BUS, ID) cannot be matched. Set subidx = 1 (the .m has one
        # generator per bus) and read the dyr with ANDES's own PSS/E dyr reader.
        ss = andes.load(str(case), **kwargs)
        for mdl in (ss.PV, ss.Slack):
            mdl.subidx.v = [1] * mdl.n
        ok = andes.io.psse.read_add(ss, str(dyr))
        if not ok:
            raise RuntimeError('reading dyr failed')
        ss.files.addfile = [str(dyr)]
    else:
        ss = andes.load(str(case), addfile=str(dyr), **kwargs)
    if ss is None:
        raise RuntimeError(f'ANDES failed to load {name}')

    if run == 'busfault':
        ss.add('Fault', dict(bus=spec['fault_bus'], tf=T_EVENT, tc=T_CLEAR, xf=FAULT_XF, rf=FAULT_RF))
    elif run == 'linetrip':
        line_idx = find_line(ss, name, spec['trip'])
        ss.add('Toggle', dict(model='Line', dev=line_idx, t=T_EVENT))
        info['trip_line_idx'] = line_idx
    ss.setup()
    return ss, info


def branch_table(ss, name):
    """List of dicts describing ANDES Lines: idx, bus1, bus2, ckt (from the raw/.m), transformer flag."""
    spec = SYSTEMS[name]
    case = REPO / spec['case']
    L = ss.Line
    rows = []
    if case.suffix == '.m':
        br = read_m_branches(case)
        assert len(br) == L.n
        for k in range(L.n):
            f, t, ckt, st, is_tf = br[k]
            assert (L.bus1.v[k], L.bus2.v[k]) == (f, t)
            rows.append(dict(idx=L.idx.v[k], bus1=f, bus2=t, ckt=ckt, trans=is_tf, u=L.u.v[k]))
    else:
        br = read_raw_branches(case)
        for k in range(L.n):
            if k < len(br):
                f, t, ckt, st = br[k]
                assert (L.bus1.v[k], L.bus2.v[k]) == (f, t), (k, L.bus1.v[k], L.bus2.v[k], f, t)
                rows.append(dict(idx=L.idx.v[k], bus1=f, bus2=t, ckt=ckt, trans=False, u=L.u.v[k]))
            else:   # transformers are appended after the branch records
                rows.append(dict(idx=L.idx.v[k], bus1=L.bus1.v[k], bus2=L.bus2.v[k], ckt=None,
                                 trans=True, u=L.u.v[k]))
    return rows


def find_line(ss, name, trip):
    f, t, ckt = trip
    for r in branch_table(ss, name):
        if r['trans']:
            continue
        if {r['bus1'], r['bus2']} == {f, t} and r['ckt'] == ckt:
            return r['idx']
    raise KeyError(f'{name}: no line {trip}')


def machines(ss):
    """Synchronous machines as list of dicts with model, uid, label and addresses."""
    out = []
    for mname in ('GENCLS', 'GENROU', 'GENSAL'):
        mdl = getattr(ss, mname, None)
        if mdl is None or mdl.n == 0:
            continue
        for i in range(mdl.n):
            gen = mdl.gen.v[i]
            sg_bus = ss.StaticGen.get(src='bus', idx=gen, attr='v')
            sg_sub = ss.StaticGen.get(src='subidx', idx=gen, attr='v')
            assert sg_bus == mdl.bus.v[i]
            out.append(dict(model=mname, i=i, idx=mdl.idx.v[i], gen=gen, bus=int(sg_bus),
                            id=clean_id(sg_sub), u=mdl.u.v[i], Sn=mdl.Sn.v[i]))
    out.sort(key=lambda d: (d['bus'], d['id']))
    for d in out:
        d['label'] = f"{d['bus']}_{d['id']}"
    return out


def machine_table(ss):
    """label -> model, ANDES idx, Sn, M=2H (machine base), controllers attached."""
    ctrl = {}
    for grp in ('Exciter', 'TurbineGov', 'PSS'):
        g = getattr(ss, grp, None)
        if g is None:
            continue
        for mname, mdl in g.models.items():
            if mdl.n == 0:
                continue
            for k in range(mdl.n):
                if grp == 'PSS':
                    syn = ss.Exciter.get(src='syn', idx=mdl.avr.v[k], attr='v')
                else:
                    syn = mdl.syn.v[k]
                ctrl.setdefault(syn, []).append(mname)
    out = {}
    for m in machines(ss):
        mdl = getattr(ss, m['model'])
        out[m['label']] = dict(model=m['model'], andes_idx=m['idx'], Sn=float(mdl.Sn.v[m['i']]),
                               M_2H_machine_base=float(mdl.M.vin[m['i']]),
                               controllers=ctrl.get(m['idx'], []))
    return out


def pf_snapshot(ss):
    """Power-flow results, taken right after PFlow.run() (before TDS init disables the static gens)."""
    buses = [(int(b), float(ss.Bus.v.v[k]), float(np.degrees(ss.Bus.a.v[k])))
             for k, b in enumerate(ss.Bus.idx.v)]
    gens = []
    for mdl in (ss.PV, ss.Slack):
        for k in range(mdl.n):
            gens.append((int(mdl.bus.v[k]), clean_id(mdl.subidx.v[k]), float(mdl.p.v[k]), float(mdl.q.v[k]),
                         mdl.class_name, int(mdl.u.v[k])))
    gens.sort(key=lambda r: (r[0], r[1]))
    return dict(buses=buses, gens=gens, niter=int(ss.PFlow.niter),
                mismatch=[float(m) for m in ss.PFlow.mis])


def pf_outputs(pf, name, outdir):
    with open(outdir / f'powerflow_{name}.csv', 'w') as fh:
        fh.write('bus,vm,va_deg\n')
        for b, vm, va in pf['buses']:
            fh.write(f'{b},{vm!r},{va!r}\n')
    with open(outdir / f'powerflow_{name}_gen.csv', 'w') as fh:
        fh.write('bus,id,p,q\n')
        for r in pf['gens']:
            fh.write(f'{r[0]},{r[1]},{r[2]!r},{r[3]!r}\n')


def bus_subset(ss, name):
    """Buses written as v_bus_<n>.

    'auto': all buses, except for the systems in REDUCED_VBUS, which keep buses with a
    generator or a load plus the event buses.
    'all': every bus; 'genload': the reduced rule for every system;
    'events' (default): all buses, except for the systems in REDUCED_VBUS, which keep just
    the fault bus and the tripped line's ends.
    """
    buses = [int(b) for b in ss.Bus.idx.v]
    spec = SYSTEMS[name]
    events = {spec['fault_bus'], spec['trip'][0], spec['trip'][1]}
    mode = VBUS_MODE
    if mode == 'all' or (mode in ('auto', 'events') and name not in REDUCED_VBUS):
        return buses
    if mode == 'events':
        return [b for b in buses if b in events]
    keep = set(int(b) for b in ss.PQ.bus.v)
    keep |= set(int(b) for b in ss.PV.bus.v) | set(int(b) for b in ss.Slack.bus.v)
    keep |= events
    return [b for b in buses if b in keep]


# systems whose CSVs keep v_bus only for buses with a generator or a load (size)
REDUCED_VBUS = {'npcc_full', 'wecc_full', 'wecc_gencls'}
VBUS_MODE = 'events'      # see bus_subset(); --vbus (default 'events', as delivered)
FLOAT_DIGITS = 12         # 0: repr (shortest round-trip, full precision); N: '%.Ng'; --digits (default 12)


def run_tds(ss, tf, h, tol=None):
    # Simulate half a step past tf: ANDES accumulates t += h, so with tf itself
    # the last step can be ~1e-13 s long and then fails to converge.
    ss.TDS.config.tf = tf + h / 2
    ss.TDS.config.tstep = h
    ss.TDS.config.fixt = 1
    ss.TDS.config.tol = TDS_TOL if tol is None else tol
    ss.PFlow.run()
    if not ss.PFlow.converged:
        raise RuntimeError('power flow did not converge')
    ss._pf_snapshot = pf_snapshot(ss)
    t0 = time.perf_counter()
    ss.TDS.init()
    t1 = time.perf_counter()
    ok = ss.TDS.run()
    t2 = time.perf_counter()
    ss.dae.ts.unpack(df=False)
    return ok, t1 - t0, t2 - t1


def sample(ss, name, tf):
    """Return (header, matrix) sampled at 10 ms with the CSV columns."""
    ts = ss.dae.ts
    t = np.asarray(ts.t, dtype=float)
    X = ts.x
    Y = ts.y
    n_out = int(round(tf / SAMPLE_DT)) + 1
    grid = np.round(np.arange(n_out) * SAMPLE_DT, 10)

    def interp(col):
        return np.interp(grid, t, col)

    cols = OrderedDict()
    cols['t'] = grid
    for m in machines(ss):
        mdl = getattr(ss, m['model'])
        i = m['i']
        lab = m['label']
        cols[f'delta_deg_{lab}'] = np.degrees(interp(X[:, mdl.delta.a[i]]))
        cols[f'omega_{lab}'] = interp(X[:, mdl.omega.a[i]])
        cols[f'v_t_{lab}'] = interp(Y[:, mdl.v.a[i]])
        cols[f'e_f_{lab}'] = interp(Y[:, mdl.vf.a[i]])
        cols[f'p_e_{lab}'] = interp(Y[:, mdl.Pe.a[i]])
        cols[f'p_m_{lab}'] = interp(Y[:, mdl.tm.a[i]])
    busidx = [int(b) for b in ss.Bus.idx.v]
    keep = bus_subset(ss, name)
    for b in keep:
        k = busidx.index(b)
        cols[f'v_bus_{b}'] = interp(Y[:, ss.Bus.v.a[k]])
    return cols, t


def write_csv(cols, path):
    keys = list(cols.keys())
    n = len(cols['t'])
    fmt = repr if FLOAT_DIGITS == 0 else (lambda x: f'{x:.{FLOAT_DIGITS}g}')
    with open(path, 'w') as fh:
        fh.write(','.join(keys) + '\n')
        for r in range(n):
            vals = [repr(round(float(cols['t'][r]), 10))]
            vals += [fmt(float(cols[k][r])) for k in keys[1:]]
            fh.write(','.join(vals) + '\n')


def rel_angles(cols):
    keys = [k for k in cols if k.startswith('delta_deg_')]
    ref = cols[keys[0]]
    return {k: cols[k] - ref for k in keys[1:]}, keys[0]


def run_case(name, run, h, tol=None):
    """Load + PF + TDS for one case. Returns dict of results (cols, timing, log)."""
    handler = ListHandler()
    alog = logging.getLogger('andes')
    alog.addHandler(handler)
    try:
        w0 = time.perf_counter()
        ss, info = load_system(name, run)
        ok, t_init, t_tds = run_tds(ss, TF[run], h, tol=tol)
        wall = time.perf_counter() - w0
        if not ok or ss.dae.ts.t[-1] < TF[run]:
            raise RuntimeError(f'{name} {run}: TDS failed / stopped at t={ss.dae.ts.t[-1]}: {handler.records}')
        cols, t_raw = sample(ss, name, TF[run])
    finally:
        alog.removeHandler(handler)
    dt = np.diff(t_raw)
    res = dict(ok=bool(ok), ss=ss, cols=cols, wall=wall, t_init=t_init, t_tds=t_tds,
               n_steps=int(len(t_raw) - 1), t_end=float(t_raw[-1]),
               min_step=float(dt.min()), max_step=float(dt.max()),
               n_steps_not_h=int(np.sum(np.abs(dt - h) > 1e-12)),
               interp_err=interp_error_bound(ss, t_raw),
               log=handler.records, info=info)
    return res


def interp_error_bound(ss, t):
    """Rough bound of the linear-interpolation error (max |x''| h^2 / 8 from second differences)
    for rotor angles (deg) and bus voltages, ignoring the 2 stored points around each event."""
    X, Y = ss.dae.ts.x, ss.dae.ts.y
    cols = {'delta_deg': [], 'v_bus': []}
    for m in machines(ss):
        mdl = getattr(ss, m['model'])
        cols['delta_deg'].append(np.degrees(X[:, mdl.delta.a[m['i']]]))
    for k in range(ss.Bus.n):
        cols['v_bus'].append(Y[:, ss.Bus.v.a[k]])
    ev = [T_EVENT, T_CLEAR]
    out = {}
    h1 = t[1:-1] - t[:-2]
    h2 = t[2:] - t[1:-1]
    near = np.zeros(len(t) - 2, dtype=bool)
    for te in ev:
        near |= (np.abs(t[1:-1] - te) < 2e-3)
    for key, arrs in cols.items():
        worst = 0.0
        for x in arrs:
            d2 = 2 * ((x[2:] - x[1:-1]) / h2 - (x[1:-1] - x[:-2]) / h1) / (h1 + h2)   # x''
            hloc = np.maximum(h1, h2)
            e = np.abs(d2) * hloc ** 2 / 8
            e[near] = 0.0
            worst = max(worst, float(e.max()))
        out[key] = worst
    return out


def flat_drift(cols):
    """Largest deviation from t=0 over the run (equilibrium check)."""
    out = {}
    rel, _ = rel_angles(cols)
    out['max_rel_angle_drift_deg'] = float(max((np.abs(v - v[0]).max() for v in rel.values()), default=0.0))
    for pref in ('omega_', 'v_bus_', 'v_t_', 'p_e_', 'e_f_', 'p_m_'):
        ks = [k for k in cols if k.startswith(pref)]
        out[f'max_{pref.rstrip("_")}_drift'] = float(max((np.abs(cols[k] - cols[k][0]).max() for k in ks),
                                                        default=0.0))
    return out


def stability_summary(cols):
    rel, ref = rel_angles(cols)
    spread = None
    if rel:
        arr = np.vstack([cols[k] for k in cols if k.startswith('delta_deg_')])
        spread = arr.max(axis=0) - arr.min(axis=0)
    om = np.vstack([cols[k] for k in cols if k.startswith('omega_')])
    t = cols['t']
    last = t >= t[-1] - 1.0
    return dict(
        max_angle_spread_deg=float(spread.max()) if spread is not None else 0.0,
        angle_spread_t0_deg=float(spread[0]) if spread is not None else 0.0,
        angle_spread_end_deg=float(spread[-1]) if spread is not None else 0.0,
        max_abs_omega_dev=float(np.abs(om - 1).max()),
        omega_spread_last_1s=float((om[:, last].max(axis=0) - om[:, last].min(axis=0)).max()),
    )


def compare(cols_a, cols_b):
    """Largest differences between two runs on the common 10 ms grid."""
    ra, _ = rel_angles(cols_a)
    rb, _ = rel_angles(cols_b)
    out = {}
    out['max_rel_angle_diff_deg'] = float(max((np.abs(ra[k] - rb[k]).max() for k in ra), default=0.0))
    for pref in ('omega_', 'v_bus_', 'p_e_', 'e_f_', 'p_m_'):
        ks = [k for k in cols_a if k.startswith(pref)]
        out[f'max_{pref.rstrip("_")}_diff'] = float(max((np.abs(cols_a[k] - cols_b[k]).max() for k in ks),
                                                       default=0.0))
    return out


def main():
    global VBUS_MODE, FLOAT_DIGITS
    ap = argparse.ArgumentParser()
    ap.add_argument('--systems', nargs='*', default=list(SYSTEMS))
    ap.add_argument('--runs', nargs='*', default=list(RUNS))
    ap.add_argument('--no-check', action='store_true', help='skip the 2h convergence runs')
    ap.add_argument('--outdir', default=str(HERE))
    ap.add_argument('--timing', action='store_true', help='only measure TDS wall time (see README)')
    ap.add_argument('--vbus', choices=('auto', 'all', 'genload', 'events'), default=VBUS_MODE,
                    help='which v_bus_<n> columns to write (see bus_subset); default %(default)s')
    ap.add_argument('--digits', type=int, default=FLOAT_DIGITS,
                    help='significant digits of the CSV floats; 0 = repr; default %(default)s')
    args = ap.parse_args()
    VBUS_MODE, FLOAT_DIGITS = args.vbus, args.digits

    andes.config_logger(stream_level=logging.WARNING)
    outdir = Path(args.outdir)
    outdir.mkdir(parents=True, exist_ok=True)

    if args.timing:
        return timing(outdir)

    logpath = outdir / 'runlog.json'
    runlog = json.loads(logpath.read_text()) if logpath.exists() else {}
    runlog['_meta'] = dict(andes=andes.__version__, python=platform.python_version(),
                           numpy=np.__version__, date=datetime.date.today().isoformat(),
                           command=' '.join(shlex.quote(a) for a in [sys.executable] + sys.argv),
                           config_options=CONFIG_OPTIONS, tds_tol=TDS_TOL, vbus=VBUS_MODE,
                           digits=FLOAT_DIGITS)
    for name in args.systems:
        spec = SYSTEMS[name]
        for run in args.runs:
            key = f'{name}_{run}'
            print(f'=== {key} (h = 1/{round(1 / spec["h"])} s)', flush=True)
            res = run_case(name, run, spec['h'])
            if run == 'flat':
                pf_outputs(res['ss']._pf_snapshot, name, outdir)
                runlog.setdefault('_powerflow', {})[name] = dict(
                    niter=res['ss']._pf_snapshot['niter'], mismatch=res['ss']._pf_snapshot['mismatch'],
                    max_abs_v_outside_0p8_1p2=[b for b, vm, va in res['ss']._pf_snapshot['buses']
                                               if vm < 0.8 or vm > 1.2])
                runlog.setdefault('_machines', {})[name] = machine_table(res['ss'])
            write_csv(res['cols'], outdir / f'{key}.csv')
            entry = dict(h=spec['h'], ok=res['ok'], wall_s=res['wall'], tds_s=res['t_tds'],
                         tds_init_s=res['t_init'], n_steps=res['n_steps'], t_end=res['t_end'],
                         min_step=res['min_step'], max_step=res['max_step'],
                         n_steps_not_h=res['n_steps_not_h'], interp_err_bound=res['interp_err'],
                         stability=stability_summary(res['cols']), andes_log=res['log'],
                         columns=len(res['cols']),
                         dropped_dyr_records=res['info']['dropped_dyr_records'])
            if 'derived_raw' in res['info']:
                entry['derived_raw'] = res['info']['derived_raw']
            if run == 'flat':
                entry['flat_drift'] = flat_drift(res['cols'])
            if run == 'busfault':
                entry.update(fault_bus=spec['fault_bus'], xf=FAULT_XF, rf=FAULT_RF,
                             tf=T_EVENT, tc=T_CLEAR)
            if run == 'linetrip':
                entry.update(trip=spec['trip'], trip_line_idx=res['info']['trip_line_idx'])
            print(json.dumps({k: v for k, v in entry.items() if k != 'andes_log'}, indent=1), flush=True)
            del res['ss']
            if not args.no_check:
                res2 = run_case(name, run, 2 * spec['h'])
                entry['check_2h'] = dict(h=2 * spec['h'], ok=res2['ok'], wall_s=res2['wall'],
                                         n_steps=res2['n_steps'], n_steps_not_h=res2['n_steps_not_h'],
                                         **compare(res['cols'], res2['cols']))
                print(json.dumps(entry['check_2h'], indent=1), flush=True)
                del res2
            runlog[key] = entry
            logpath.write_text(json.dumps(runlog, indent=1, sort_keys=True))


def timing(outdir):
    """TDS-only wall time: TDS.init() and TDS.run() (excludes load, setup and power flow).
    Measured with ANDES's default TDS tol (1e-4) and with the reference tol."""
    out = {}
    for name in ('npcc_full', 'ieee39_full'):
        for hinv in (30, 600):
            for tol in (1e-4, TDS_TOL):
                ss, _ = load_system(name, 'busfault')
                ok, t_init, t_tds = run_tds(ss, TF['busfault'], 1 / hinv, tol=tol)
                key = f'{name}_busfault_h=1/{hinv}_tol={tol:g}'
                out[key] = dict(ok=bool(ok), tds_run_s=t_tds, tds_init_s=t_init,
                                n_steps=int(len(ss.dae.ts.t) - 1), t_end=float(ss.dae.ts.t[-1]))
                print(key, out[key], flush=True)
                del ss
    p = outdir / 'timing.json'
    p.write_text(json.dumps(out, indent=1))


if __name__ == '__main__':
    main()
