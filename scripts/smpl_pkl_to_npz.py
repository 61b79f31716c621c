#!/usr/bin/env python3
"""Converts the official SMPL model (.pkl, from the SMPL project's site after
accepting its licence) to the .npz that AinB Studio reads (--smpl FILE or
$AINB_SMPL_MODEL). Needs only numpy: chumpy and scipy objects inside the
pickle are read without importing those packages.

usage: smpl_pkl_to_npz.py SMPL_NEUTRAL.pkl OUT.npz
"""
import os
import pickle
import sys
import tempfile

import numpy as np

ARRAYS = ["v_template", "shapedirs", "posedirs", "J_regressor", "weights", "kintree_table", "f"]


class _Stub:
    """Stands in for chumpy.Ch and scipy.sparse matrices while unpickling."""

    def __init__(self, *args, **kwargs):
        self.state = {}

    def __setstate__(self, state):
        self.state = state if isinstance(state, dict) else {"_tuple": state}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module.startswith("chumpy") or module.startswith("scipy"):
            return type(name, (_Stub,), {"_kind": module + "." + name})
        return super().find_class(module, name)


def to_array(value, key):
    if isinstance(value, np.ndarray):
        return value
    if isinstance(value, _Stub):
        kind = type(value)._kind
        st = value.state
        if "x" in st:  # chumpy.Ch keeps its value in x
            return np.asarray(st["x"])
        if "csc" in kind or "csr" in kind:
            shape = st.get("_shape")
            data, indices, indptr = st["data"], st["indices"], st["indptr"]
            dense = np.zeros(shape)
            major = shape[1] if "csc" in kind else shape[0]
            for m in range(major):
                for p in range(indptr[m], indptr[m + 1]):
                    if "csc" in kind:
                        dense[indices[p], m] = data[p]
                    else:
                        dense[m, indices[p]] = data[p]
            return dense
        raise SystemExit(f"{key}: cannot read {kind} from the pickle")
    return np.asarray(value)


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    src, dst = argv[1], argv[2]
    try:
        with open(src, "rb") as fh:
            model = _Unpickler(fh, encoding="latin1").load()
    except (OSError, pickle.UnpicklingError, EOFError) as e:
        print(f"{src}: cannot read the SMPL pickle ({e})", file=sys.stderr)
        return 1
    out = {}
    for key in ARRAYS:
        if key not in model:
            print(f"{src}: the pickle lacks '{key}' (is this an SMPL model?)", file=sys.stderr)
            return 1
        a = to_array(model[key], key)
        out[key] = a.astype(np.int64) if key in ("kintree_table", "f") else a.astype(np.float64)
    if out["kintree_table"].shape != (2, 24):
        print(f"{src}: kintree_table is {out['kintree_table'].shape}, SMPL has (2, 24)", file=sys.stderr)
        return 1
    folder = os.path.dirname(os.path.abspath(dst))
    fd, tmp = tempfile.mkstemp(suffix=".npz", dir=folder)
    os.close(fd)
    try:
        np.savez(tmp, **out)
        os.replace(tmp, dst)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    print(f"wrote {dst}: {out['v_template'].shape[0]} vertices, {out['f'].shape[0]} faces, "
          f"{out['shapedirs'].shape[2]} shape components")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
