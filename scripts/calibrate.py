#!/usr/bin/env python3
"""Calibration of the built-in brake case to the paper's coalescence pattern (Fig. 2).

For every combination of the given case parameters, builds the reduced model with
`squeal model build --set ...`, sweeps the CEA with `squeal stability`, and scores the
Hopf points against the paper's: Hopf 1 at mu = 0.26, 1514 Hz and Hopf 2 at mu = 0.28,
920 Hz, both modes unstable up to mu = 1. The score is the largest of
|f - f_paper| / (10 % f_paper) and |mu - mu_paper| / 0.05 over both points, plus 1 for
each of: a mode that restabilizes before mu = 1, a third Hopf point; so score <= 1 means
the calibration target of docs/fe-model.md is met. Results go to a CSV table, one row per case.

    python3 scripts/calibrate.py --squeal target/release/squeal --out calib \
        --grid pad.abutment_stiffness=5e6,5.5e6,6e6 --grid disc.thickness=0.011,0.0115

Only the standard library is used.
"""
import argparse
import csv
import itertools
import json
import os
import subprocess
import sys
import tempfile

PAPER = [(0.26, 1514.0), (0.28, 920.0)]


def run_case(squeal, sets, mu_grid, workdir):
    args = [squeal, "model", "build", "--out", workdir, "--no-vtk", "--quiet"]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip()
    js = os.path.join(workdir, "stability.json")
    r = subprocess.run(
        [squeal, "stability", os.path.join(workdir, "brake.toml"), "--mu", mu_grid, "--json", js, "-q"],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        return None, r.stderr.strip()
    with open(js) as f:
        return json.load(f), ""


def score(stab):
    hopf = stab["hopf"]
    onsets = [h for h in hopf if h["kind"] == "onset"]
    onsets.sort(key=lambda h: h["mu"])
    if len(onsets) < 2:
        return float("inf"), onsets, []
    first_two = onsets[:2]
    # Assign our two points to the paper's by frequency.
    a, b = first_two
    if abs(a["frequency_hz"] - PAPER[0][1]) + abs(b["frequency_hz"] - PAPER[1][1]) > abs(
        b["frequency_hz"] - PAPER[0][1]
    ) + abs(a["frequency_hz"] - PAPER[1][1]):
        a, b = b, a
    s = 0.0
    for (mu_p, f_p), h in zip(PAPER, (a, b)):
        s = max(s, abs(h["frequency_hz"] - f_p) / (0.1 * f_p), abs(h["mu"] - mu_p) / 0.05)
    modes = {h["mode"] for h in first_two}
    restab = [h for h in hopf if h["kind"] != "onset" and h["mode"] in modes]
    s += len(restab) + (1 if len(onsets) > 2 else 0)
    return s, (a, b), onsets[2:]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--squeal", default="target/release/squeal")
    ap.add_argument("--out", default="calibration")
    ap.add_argument("--mu", default="0:1:0.02", help="mu grid of the CEA sweep")
    ap.add_argument("--grid", action="append", default=[], help="KEY=V1,V2,... (repeatable)")
    ap.add_argument("--set", action="append", default=[], help="fixed KEY=VALUE for every case")
    a = ap.parse_args()
    keys, values = [], []
    for g in a.grid:
        k, v = g.split("=", 1)
        keys.append(k)
        values.append(v.split(","))
    os.makedirs(a.out, exist_ok=True)
    table = os.path.join(a.out, "calibration.csv")
    rows = []
    for combo in itertools.product(*values) if values else [()]:
        sets = a.set + [f"{k}={v}" for k, v in zip(keys, combo)]
        with tempfile.TemporaryDirectory() as d:
            stab, err = run_case(a.squeal, sets, a.mu, d)
        if stab is None:
            print(" ".join(sets), "FAILED:", err, flush=True)
            continue
        s, pair, extra = score(stab)
        desc = "; ".join(f"{h['mu']:.3f}@{h['frequency_hz']:.0f}Hz" for h in pair) if pair else "-"
        more = "; ".join(f"{h['mu']:.3f}@{h['frequency_hz']:.0f}Hz" for h in extra)
        hopf_all = "; ".join(f"{h['kind'][:4]} {h['mu']:.3f}@{h['frequency_hz']:.0f}" for h in stab["hopf"])
        print(f"{s:7.3f}  {' '.join(sets)}  |  {desc}  |  extra: {more}  |  {hopf_all}", flush=True)
        rows.append([f"{s:.4f}"] + list(combo) + [desc, more, hopf_all])
        rows.sort(key=lambda r: float(r[0]))
        tmp = table + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["score"] + keys + ["hopf_matched", "extra_onsets", "all_hopf"])
            w.writerows(rows)
        os.replace(tmp, table)
    if rows:
        print("best:", rows[0])
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main())
