#!/usr/bin/env python3
"""test_sobol_layout.py - the exports of a saltelli sweep read as OpenTURNS and
SALib read them (docs/sensitivity.md), checked without either installed:

- `export --csv` (idx order) is OpenTURNS' SobolIndicesExperiment layout: blocks
  A, B, E_1 .. E_d of N rows, E_i = A with column i from B;
- SALib's sobol.analyze formulas (Y standardized over all rows; A = Y[0::d+2],
  B = Y[d+1::d+2], AB_j = Y[j+1::d+2]; S1 = mean(B (AB - A)) / var(A, B),
  ST = mean((A - AB)^2) / (2 var(A, B))), written out here on the
  `sobol_salib` view, give railcal's sobol_indices to 1e-12.

usage: test_sobol_layout.py RAILCAL SWEEP_FILE"""
import csv
import io
import subprocess
import sys
import tempfile

exe, sweep = sys.argv[1], sys.argv[2]


def export(db, table=None):
    cmd = [exe, "export", db, "--csv"] + (["--table", table] if table else [])
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return list(csv.DictReader(io.StringIO(out)))


with tempfile.TemporaryDirectory() as tmp:
    db = tmp + "/s.db"
    subprocess.run([exe, "batch", sweep, "--plan", "saltelli", "--samples", "64", "--quiet",
                    "--out", db], check=True, stdout=subprocess.DEVNULL)
    rows = export(db)
    salib = export(db, "sobol_salib")
    ind = export(db, "sobol_indices")

hdr = list(rows[0].keys())
inputs = hdr[1:hdr.index("outcome")]
d = len(inputs)
N = len(rows) // (d + 2)
assert N == 64 and len(rows) == N * (d + 2), (N, len(rows))
# OpenTURNS' layout
for r in range(N):
    a, b = rows[r], rows[N + r]
    for i in range(d):
        e = rows[(2 + i) * N + r]
        for j, k in enumerate(inputs):
            assert e[k] == (b[k] if j == i else a[k]), (r, i, k)
# SALib's formulas on SALib's order
sh = list(salib[0].keys())
assert sh[:4] == ["block_index", "block", "row", "idx"], sh[:4]
assert sh[4:4 + d] == inputs
step = d + 2
failures = 0
for metric in ("E_f", "v_ring"):
    Y = [float(r[metric]) for r in salib]
    m = sum(Y) / len(Y)
    sd = (sum((y - m) ** 2 for y in Y) / len(Y)) ** 0.5
    Y = [(y - m) / sd for y in Y]
    A, B = Y[0::step], Y[step - 1::step]
    AB = [Y[j + 1::step] for j in range(d)]
    both = A + B
    mu = sum(both) / len(both)
    V = sum((x - mu) ** 2 for x in both) / len(both)
    ref = {r["input"]: r for r in ind if r["metric"] == metric and r["kind"] == "index"}
    for j, k in enumerate(inputs):
        S = sum(B[q] * (AB[j][q] - A[q]) for q in range(N)) / N / V
        ST = 0.5 * sum((A[q] - AB[j][q]) ** 2 for q in range(N)) / N / V
        if abs(S - float(ref[k]["S"])) > 1e-12 or abs(ST - float(ref[k]["ST"])) > 1e-12:
            print(f"{metric} {k}: SALib S {S} ST {ST}, railcal {ref[k]['S']} {ref[k]['ST']}")
            failures += 1
sys.exit(1 if failures else 0)
