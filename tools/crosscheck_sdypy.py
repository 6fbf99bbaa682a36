#!/usr/bin/env python3
"""Cross-check feeddrive's identification against sdypy-EMA's LSCF on the same data (dev only).

Reads the files that the documented run of `tests/identify_realistic.rs` writes
(`FEEDDRIVE_CSV_DIR=dir FEEDDRIVE_SEEDS=50 cargo test --test identify_realistic --
--ignored documented_run`): per seed `draw_<seed>.csv` (a feeddrive FRF table,
`position_m,input,output,freq_hz,re,im`), `truth_<seed>.csv` and `feeddrive_<seed>.csv`.
For each draw it runs sdypy-EMA (`Model(...).get_poles('lscf')`, its stabilisation chart, poles
picked automatically as below) and prints found / missed / spurious counts and the frequency and
damping errors of both tools, with the same scoring as `feeddrive::identify::realistic::score`
(a true mode is found if an identified mode lies within 1 %; required if it stands >= 4x over
the floor in some channel).

sdypy-EMA has no automatic pole picking (its `select_poles` is a GUI): two pickers stand in for
the analyst:
* `auto`: every cluster (0.5 % in frequency) of poles that sdypy's own stability test marks
  stable in frequency (1 %) and damping (5 %) in at least 30 % of the orders, passed to
  `select_closest_poles`;
* `oracle`: the true natural frequencies passed to `select_closest_poles` (an analyst who
  knows where the modes are; the best sdypy can do).

Usage: python3 tools/crosscheck_sdypy.py DIR [--order 60] [--seeds 1001-1050]
(venv: python3 -m venv /tmp/venv-ema && /tmp/venv-ema/bin/pip install sdypy-EMA)
"""

import argparse
import csv
import glob
import os
import re
import sys
import time
import warnings

import numpy as np


def read_frf(path):
    """The FRF table as (freq, H[n_channels, n_lines], channel names), one position."""
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            key = (r["input"], r["output"])
            rows.setdefault(key, []).append(
                (float(r["freq_hz"]), complex(float(r["re"]), float(r["im"])))
            )
    names = list(rows)
    freq = np.array([x[0] for x in rows[names[0]]])
    h = np.array([[x[1] for x in rows[k]] for k in names])
    return freq, h, names


def read_modes(path):
    out = []
    with open(path) as f:
        for r in csv.DictReader(f):
            out.append({k: float(v) for k, v in r.items()})
    return out


def score(truth, ident, required=4.0):
    """Same rule as feeddrive::identify::realistic::score."""
    matched = [None] * len(truth)
    spurious = 0
    for j, (f, _) in enumerate(ident):
        i = min(range(len(truth)), key=lambda i: abs(truth[i]["freq_hz"] / f - 1.0))
        if abs(truth[i]["freq_hz"] / f - 1.0) >= 0.01:
            spurious += 1
            continue
        k = matched[i]
        if k is None or abs(ident[k][0] - truth[i]["freq_hz"]) > abs(f - truth[i]["freq_hz"]):
            if k is not None:
                spurious += 1
            matched[i] = j
        else:
            spurious += 1
    req = found = 0
    errors = []
    for i, t in enumerate(truth):
        if t["best_over_floor"] >= required:
            req += 1
            if matched[i] is not None:
                found += 1
                f, z = ident[matched[i]]
                errors.append(
                    (f / t["freq_hz"] - 1.0, z / t["damping_ratio"] - 1.0, t["best_over_floor"])
                )
    return req, found, spurious, errors


def sdypy_identify(freq, h, order, picker, truth):
    from sdypy import EMA
    from sdypy.EMA import stabilization

    m = EMA.Model(
        frf=h,
        freq=freq,
        lower=freq[0],
        upper=freq[-1],
        pol_order_high=order,
        frf_form="receptance",
    )
    m.get_poles(method="lscf", show_progress=False)
    if picker == "oracle":
        approx = [t["freq_hz"] for t in truth]
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fn, xi, test_fn, test_xi = stabilization._stabilization(
                m.all_poles, m.n_bands * m.pol_order_high, err_fn=0.01, err_xi=0.05
            )
        stable = (test_fn > 0) & (test_xi > 0) & (xi > 0) & (xi < 0.2)
        fs = np.sort(fn[stable & (fn >= freq[0]) & (fn <= freq[-1])])
        n_orders = fn.shape[1]
        approx, cur = [], []
        for f in fs:
            if cur and f / np.median(cur) - 1.0 > 0.005:
                if len(cur) >= 0.3 * n_orders:
                    approx.append(float(np.median(cur)))
                cur = []
            cur.append(f)
        if cur and len(cur) >= 0.3 * n_orders:
            approx.append(float(np.median(cur)))
    if not approx:
        return []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m.select_closest_poles(approx, f_window=10)
    out = sorted(set(zip(np.asarray(m.nat_freq).tolist(), np.asarray(m.nat_xi).tolist())))
    return [(f, z) for f, z in out if f > 0]


def q(v, p):
    return float(np.quantile(np.abs(v), p)) * 100 if len(v) else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--order", type=int, default=60)
    ap.add_argument("--seeds", default=None, help="e.g. 1001-1050")
    args = ap.parse_args()
    seeds = sorted(
        int(re.search(r"draw_(\d+)\.csv", p).group(1))
        for p in glob.glob(os.path.join(args.dir, "draw_*.csv"))
    )
    if args.seeds:
        a, b = (int(x) for x in args.seeds.split("-"))
        seeds = [s for s in seeds if a <= s <= b]
    tools = ["feeddrive", "sdypy auto", "sdypy oracle"]
    tot = {k: [0, 0, 0, [], 0, 0.0] for k in tools}  # req, found, spurious, errors, all-found draws, time
    for seed in seeds:
        freq, h, _ = read_frf(os.path.join(args.dir, f"draw_{seed}.csv"))
        truth = read_modes(os.path.join(args.dir, f"truth_{seed}.csv"))
        fd = [
            (r["freq_hz"], r["damping_ratio"])
            for r in read_modes(os.path.join(args.dir, f"feeddrive_{seed}.csv"))
        ]
        res = {"feeddrive": (fd, 0.0)}
        for picker in ["auto", "oracle"]:
            t0 = time.time()
            res[f"sdypy {picker}"] = (
                sdypy_identify(freq, h, args.order, picker, truth),
                time.time() - t0,
            )
        line = [f"seed {seed}:"]
        for k in tools:
            ident, dt = res[k]
            req, found, spur, err = score(truth, ident)
            t = tot[k]
            t[0] += req
            t[1] += found
            t[2] += spur
            t[3] += err
            t[4] += int(found == req)
            t[5] += dt
            line.append(f"{k} {found}/{req} ({spur} spurious)")
        print("  ".join(line), flush=True)
    n = len(seeds)
    print(f"\n{n} draws, sdypy-EMA LSCF up to order {args.order} (orders 2..{2 * args.order} step 2)\n")
    print("| tool | modes ≥ 4× floor found | draws with all found | spurious per draw | "
          "f error median / 95 % (≥ 20× floor) | ζ error median / 95 % (≥ 20× floor) | "
          "f error 95 % (4–20×) | ζ error 95 % (4–20×) | s per draw |")
    print("|---|---|---|---|---|---|---|---|---|")
    for k in tools:
        req, found, spur, err, allf, dt = tot[k]
        strong = [e for e in err if e[2] >= 20]
        weak = [e for e in err if e[2] < 20]
        fs, zs = [e[0] for e in strong], [e[1] for e in strong]
        fw, zw = [e[0] for e in weak], [e[1] for e in weak]
        print(
            f"| {k} | {found}/{req} ({100 * found / max(req, 1):.1f} %) | {allf}/{n} | "
            f"{spur / max(n, 1):.2f} | {q(fs, 0.5):.3f} / {q(fs, 0.95):.3f} % | "
            f"{q(zs, 0.5):.2f} / {q(zs, 0.95):.2f} % | {q(fw, 0.95):.3f} % | {q(zw, 0.95):.1f} % | "
            f"{dt / max(n, 1):.2f} |"
        )


if __name__ == "__main__":
    sys.exit(main())
