#!/usr/bin/env python3
"""Writes a small SMPL-like pickle (chumpy arrays and a scipy-style sparse
J_regressor, faked without those packages), converts it with
scripts/smpl_pkl_to_npz.py and checks the arrays. Exit 0 = pass."""
import os
import pickle
import subprocess
import sys
import tempfile
import types

import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
out_dir = tempfile.mkdtemp()

# Fake 'chumpy.ch.Ch' and 'scipy.sparse._csc.csc_matrix' classes so the
# pickle names them exactly as the official file does.
for name in ["chumpy", "chumpy.ch", "scipy", "scipy.sparse", "scipy.sparse._csc"]:
    sys.modules[name] = types.ModuleType(name)


class Ch:
    def __init__(self, x):
        self.x = x

    def __getstate__(self):
        return {"x": self.x}


class csc_matrix:
    def __init__(self, dense):
        self._shape = dense.shape
        data, indices, indptr = [], [], [0]
        for c in range(dense.shape[1]):
            for r in range(dense.shape[0]):
                if dense[r, c] != 0:
                    data.append(dense[r, c])
                    indices.append(r)
            indptr.append(len(data))
        self.data, self.indices, self.indptr = np.array(data), np.array(indices), np.array(indptr)

    def __getstate__(self):
        return {"_shape": self._shape, "data": self.data, "indices": self.indices, "indptr": self.indptr}


Ch.__module__ = "chumpy.ch"
sys.modules["chumpy.ch"].Ch = Ch
csc_matrix.__module__ = "scipy.sparse._csc"
sys.modules["scipy.sparse._csc"].csc_matrix = csc_matrix

V = 30
rng = np.random.default_rng(0)
jreg = np.zeros((24, V))
for j in range(24):
    jreg[j, j] = 1.0
parents = [4294967295, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21]
model = {
    "v_template": Ch(rng.normal(size=(V, 3))),
    "shapedirs": Ch(rng.normal(size=(V, 3, 10)) * 0.01),
    "posedirs": rng.normal(size=(V, 3, 207)) * 0.001,
    "J_regressor": csc_matrix(jreg),
    "weights": np.eye(V, 24),
    "kintree_table": np.array([parents, list(range(24))]),
    "f": np.array([[0, 1, 2], [2, 3, 4]], dtype=np.uint32),
}
src = os.path.join(out_dir, "smpl.pkl")
with open(src, "wb") as fh:
    pickle.dump(model, fh, protocol=2)
dst = os.path.join(out_dir, "smpl.npz")
r = subprocess.run([sys.executable, os.path.join(root, "scripts/smpl_pkl_to_npz.py"), src, dst], capture_output=True, text=True)
assert r.returncode == 0, r.stderr
z = np.load(dst)
assert np.allclose(z["J_regressor"], jreg)
assert np.allclose(z["v_template"], model["v_template"].x)
assert z["kintree_table"].shape == (2, 24)
bad = subprocess.run([sys.executable, os.path.join(root, "scripts/smpl_pkl_to_npz.py"), dst, dst + "2"], capture_output=True, text=True)
assert bad.returncode != 0 and "cannot read" in bad.stderr, bad.stderr
print(dst)
