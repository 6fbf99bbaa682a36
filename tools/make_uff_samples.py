#!/usr/bin/env python3
"""Write the UFF58 files of tests/data/uff/ with pyuff (dev-only; the files are shipped).

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install pyuff==2.5.8 sdypy-EMA==0.31.0
    /tmp/venv/bin/python tools/make_uff_samples.py PYUFF_DATA_DIR tests/data/uff

PYUFF_DATA_DIR holds meas_point_{1,2,3}.txt of github.com/ladisk/pyuff (data/, MIT licence):
measured accelerances of a free-free beam, one response point, hammer at three points, lines
0..1000 Hz every 1 Hz (pyuff's showcase writes them to UFF58 the same way).

Files written:
* beam_accelerance_ascii.uff / beam_accelerance_bin.uff: the three measured accelerances
  (response node 1 +z, references 1, 2, 3 +z; func_type 4, ordinate 12 acceleration over 13 force).
* synthetic_2dof_ascii.uff / synthetic_2dof_bin.uff: the closed form of synthetic() below
  (receptance, 2 modes), even spacing 5..200 Hz at 0.5 Hz, plus its coherence (func_type 6, real).
* synthetic_uneven_ascii.uff: the first FRF of the closed form on uneven lines (abscissa_spacing 0).
"""
import os
import sys
import numpy as np
import pyuff


def synthetic(f_hz):
    """Receptance of two modes: 40 Hz, 1 %, modal constant 1e-3; 120 Hz, 2 %, 2e-3 (m/N, rad/s)."""
    s = 2j * np.pi * f_hz
    h = np.zeros_like(s)
    for fn, zeta, a in [(40.0, 0.01, 1e-3), (120.0, 0.02, 2e-3)]:
        wn = 2 * np.pi * fn
        p = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
        h += a / (s - p) + np.conj(a) / (s - np.conj(p))
    return h


def frf_set(rsp, ref, x, h, spec, even=True, name="TestCase", func_type=4):
    return pyuff.prepare_58(
        func_type=func_type, rsp_node=rsp, rsp_dir=3, ref_node=ref, ref_dir=3,
        data=h, x=x, id1="feeddrive test data", rsp_ent_name=name, ref_ent_name=name,
        abscissa_spacing=1 if even else 0, abscissa_spec_data_type=18,
        ordinate_spec_data_type=spec, orddenom_spec_data_type=13 if func_type == 4 else 0,
        binary=0)


def write(path, sets, binary):
    # mode "add" on a new file: in binary mode pyuff 2.5.8's "overwrite" reopens the file for
    # the data and truncates the header it has just written
    if os.path.exists(path):
        os.remove(path)
    u = pyuff.UFF(path)
    for d in sets:
        d = dict(d)
        d["binary"] = 1 if binary else 0
        u.write_sets(d, mode="add")
    # pyuff reads its file back to the same numbers
    back = pyuff.UFF(path).read_sets()
    back = back if isinstance(back, list) else [back]
    assert len(back) == len(sets), path
    for a, b in zip(sets, back):
        assert np.max(np.abs(np.asarray(a["data"]) - b["data"])) <= 1e-10 * np.max(np.abs(a["data"])), path


def main(src, dst):
    beam = []
    for i in (1, 2, 3):
        h = np.genfromtxt(f"{src}/meas_point_{i}.txt", dtype=complex)
        beam.append(frf_set(1, i, np.arange(0, len(h), dtype=float), h, 12))
    write(f"{dst}/beam_accelerance_ascii.uff", beam, False)
    write(f"{dst}/beam_accelerance_bin.uff", beam, True)

    f = np.arange(5.0, 200.0 + 1e-9, 0.5)
    h = synthetic(f)
    coh = 1.0 - 0.5 * np.exp(-((f - 80.0) / 10.0) ** 2)
    syn = [frf_set(1, 1, f, h, 8), frf_set(1, 1, f, coh, 0, func_type=6)]
    write(f"{dst}/synthetic_2dof_ascii.uff", syn, False)
    write(f"{dst}/synthetic_2dof_bin.uff", syn, True)

    fu = np.concatenate([np.arange(5.0, 60.0, 0.25), np.arange(60.0, 200.0, 1.0)])
    write(f"{dst}/synthetic_uneven_ascii.uff", [frf_set(2, 1, fu, synthetic(fu), 8, even=False)], False)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
