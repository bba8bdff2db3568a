#!/usr/bin/env python3
"""A ramp-matched GLR on the fault estimate, measured offline (docs/tuning.md,
"Decision kinds compared"): not a decision kind of hosmo, an experiment.

For each joint the statistic is max over onsets m (a geometric grid of lags
1..W samples) of |sum_k k u_{t-m+k}| / sqrt(sum_k k^2), the generalised
likelihood ratio of a ramp that started m samples ago in white noise. Its
limit is MARGIN x its peak on the tuning group's fault-free runs and the
measured excitation log (as `hosmo export --calibrate` sets eq. (19)'s
thresholds). It is then run on the hold-out runs and on the unseen slow-fault
and §VII runs, against the config's own alarms (its fixed thresholds).

Usage (from the repository root, after scripts/build.sh):
  hosmo identify --robot configs/robots/comau_smart3.yaml --out M.yaml datasets/comau/excitation.csv
  hosmo tune --model M.yaml --seed 1 --calibrate datasets/comau/excitation.csv \
       --out thr.yaml --write-logs LOGS
  scripts/experiments/glr-ramp.py build/release/hosmo thr.yaml LOGS W MARGIN
Python 3 standard library only; about 10 s.
"""
import csv, glob, math, os, subprocess, sys, tempfile

hosmo, cfg, logs, W, margin = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
lags = sorted({int(round(1.3 ** k)) for k in range(60) if 1.3 ** k <= W})
den = {m: math.sqrt(m * (m + 1) * (2 * m + 1) / 6) for m in lags}
tmp = tempfile.mkdtemp()
warmup = 1.0


def load(f):
    rows = csv.reader(l for l in open(f) if not l.startswith('#'))
    head = next(rows)
    return head, [[float(x) for x in r] for r in rows]


def glr(x):
    p0, p1 = [0.0], [0.0]
    for i, v in enumerate(x):
        p0.append(p0[-1] + v)
        p1.append(p1[-1] + i * v)
    out = []
    for i in range(len(x)):
        best = 0.0
        for m in lags:
            if m > i + 1:
                break
            s = i - m + 1
            best = max(best, abs((p1[i + 1] - p1[s]) - (s - 1) * (p0[i + 1] - p0[s])) / den[m])
        out.append(best)
    return out


def run(f):
    d = os.path.join(tmp, os.path.basename(f))
    subprocess.run([hosmo, 'observe', '-q', '--config', cfg, '--out', d, f], check=True)
    h, log = load(f)
    _, diag = load(d)
    n = (len(diag[0]) - 1) // 2
    t = [r[0] for r in log]
    fcols = [h.index('fault%d' % (j + 1)) for j in range(n)] if 'fault1' in h else []
    fault = [[r[k] for k in fcols] if fcols else [0.0] * n for r in log]
    alarm = [[r[1 + j] for r in diag] for j in range(n)]
    stat = [glr([r[1 + n + j] for r in diag]) for j in range(n)]
    return t, fault, alarm, stat, n


calibration = sorted(glob.glob(logs + '/tuning_*fault_free*.csv')) + ['datasets/comau/excitation.csv']
limit = None
for f in calibration:
    t, _, _, stat, n = run(f)
    peak = [max(s for ti, s in zip(t, stat[j]) if ti > warmup) for j in range(n)]
    limit = peak if limit is None else [max(a, b) for a, b in zip(limit, peak)]
limit = [margin * x for x in limit]
print('GLR window %d samples, margin %.2f; limits %s' % (W, margin, ', '.join('%.3g' % x for x in limit)))

shapes = {}
fa_glr = fa_thr = 0
for f in sorted(glob.glob(logs + '/holdout_*.csv')) + ['datasets/comau/slow_faults.csv', 'datasets/comau/paper_exp.csv']:
    t, fault, alarm, stat, n = run(f)
    name = os.path.basename(f)
    N = len(t)
    up = lambda k, j: stat[j][k] > limit[j]
    if 'fault_free' in name:
        for j in range(n):
            fa_glr += sum(1 for k in range(1, N) if t[k] > warmup and up(k, j) and not up(k - 1, j))
            fa_thr += sum(1 for k in range(1, N) if t[k] > warmup and alarm[j][k] and not alarm[j][k - 1])
        continue
    shape = name.split('_')[2] if name.startswith('holdout') else name[:-4]
    for j in range(n):
        for o in range(1, N):
            if fault[o][j] != 0 and fault[o - 1][j] == 0:
                g = next((k for k in range(o, N) if any(up(k, i) for i in range(n))), None)
                a = next((k for k in range(o, N) if any(alarm[i][k] for i in range(n))), None)
                shapes.setdefault(shape, []).append((
                    1000 * (t[g] - t[o]) if g is not None and up(g, j) else None,
                    1000 * (t[a] - t[o]) if a is not None and alarm[j][a] else None))
                break
print('| events | n | fixed thresholds: mean delay (ms) | ramp GLR: mean delay (ms) | ratio |')
print('|---|---|---|---|---|')
for s, v in shapes.items():
    g = [x[0] for x in v if x[0] is not None]
    a = [x[1] for x in v if x[1] is not None]
    mg, ma = sum(g) / max(1, len(g)), sum(a) / max(1, len(a))
    print('| %s | %d | %.1f (%d missed or not isolated) | %.1f (%d missed or not isolated) | %.2f |'
          % (s, len(v), ma, len(v) - len(a), mg, len(v) - len(g), ma / mg if mg else float('nan')))
print('hold-out fault-free runs: %d GLR false alarms, %d with the fixed thresholds' % (fa_glr, fa_thr))
