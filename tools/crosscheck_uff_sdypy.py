#!/usr/bin/env python3
"""sdypy-EMA's LSCF/LSFD on a UFF58 file, next to feeddrive (dev-only, issue 14).

    /tmp/venv/bin/python tools/crosscheck_uff_sdypy.py tests/data/uff/beam_accelerance_bin.uff \
        --lower 10 --upper 1000 --order 60 --poles 51.5,142,279,460,687,956 \
        --feeddrive /tmp/beam_out/mode_shapes.json

sdypy-EMA 0.31.0: Model(lower, upper, pol_order_high, driving_point) + read_uff (FRF type from
the file), get_poles('lscf'), select_closest_poles(poles, f_window=4) (its default window of 50 Hz
picks duplicates on dense diagrams), get_constants('lsfd'). Prints its frequencies, damping and
the MAC of its modal constants against feeddrive's shapes (mode_shapes.json of identify --out).
"""
import argparse
import json
import time

import numpy as np
import pyuff
from sdypy import EMA


def mac(a, b):
    return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("uff")
    ap.add_argument("--lower", type=float, default=10)
    ap.add_argument("--upper", type=float, default=1000)
    ap.add_argument("--order", type=int, default=60)
    ap.add_argument("--poles", required=True)
    ap.add_argument("--f-window", type=float, default=4)
    ap.add_argument("--driving-point", type=int, default=0)
    ap.add_argument("--feeddrive")
    a = ap.parse_args()
    sets = pyuff.UFF(a.uff).read_sets()
    sets = sets if isinstance(sets, list) else [sets]
    frfs = [s for s in sets if s["func_type"] == 4]
    print(f"{a.uff}: {len(frfs)} FRFs, ordinate type {frfs[0]['ordinate_spec_data_type']}, "
          f"references {[s['ref_node'] for s in frfs]}, responses {[s['rsp_node'] for s in frfs]}")
    t0 = time.time()
    m = EMA.Model(lower=a.lower, upper=a.upper, pol_order_high=a.order,
                  driving_point=a.driving_point)
    m.read_uff(a.uff)
    m.get_poles("lscf", show_progress=False)
    approx = [float(x) for x in a.poles.split(",")]
    m.select_closest_poles(approx, f_window=a.f_window)
    m.get_constants(method="lsfd", whose_poles="own", FRF_ind="all")
    dt = time.time() - t0
    print(f"sdypy-EMA {EMA.__version__ if hasattr(EMA, '__version__') else ''}: "
          f"frf_form {m.frf_form}, {dt:.2f} s")
    fd = None
    if a.feeddrive:
        fd = json.load(open(a.feeddrive))
    print("| requested [Hz] | sdypy f [Hz] | sdypy ζ [%] | feeddrive f [Hz] | feeddrive ζ [%] | MAC(sdypy A, feeddrive φ) |")
    print("|---|---|---|---|---|---|")
    for k, (fr, f, z) in enumerate(zip(approx, m.nat_freq, m.nat_xi)):
        row = f"| {fr:g} | {f:.3f} | {100 * z:.4f} |"
        if fd:
            best = min(fd["modes"], key=lambda q: abs(q["freq_hz"] - f))
            phi = np.array([complex(*v) for v in best["shape"]])
            row += f" {best['freq_hz']:.3f} | {100 * best['damping_ratio']:.4f} | {mac(m.A[:, k], phi):.4f} |"
        print(row)
    print("sdypy autoMAC:")
    print(np.array2string(m.auto_mac().real, precision=3))


if __name__ == "__main__":
    main()
