"""compare_checkpoints.py A.h5 B.h5: every dataset of two checkpoints, bit for bit.

The run's own schedule (extra/main_schedule: when the next checkpoint or
snapshot is due) may differ between a run and its restarted twin and is left
out; everything a later step reads is compared. Exit 1 on the first difference.
"""
import sys

import h5py
import numpy as np

a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names, others = [], []
a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
b.visititems(lambda n, o: others.append(n) if isinstance(o, h5py.Dataset) else None)
if sorted(names) != sorted(others):
    sys.exit(f"different datasets: {sorted(set(names) ^ set(others))}")
for n in names:
    if n == "extra/main_schedule":
        continue
    x, y = a[n][()], b[n][()]
    if np.shape(x) != np.shape(y) or np.asarray(x).tobytes() != np.asarray(y).tobytes():
        sys.exit(f"{n} differs")
if a.attrs["step"] != b.attrs["step"] or a.attrs["time"] != b.attrs["time"]:
    sys.exit("step or time differs")
gas = sum(1 for n in names if n.startswith("extra/gas_"))
print(f"bit-identical: {len(names)} datasets ({gas} of the gas) at step {a.attrs['step']}")
