# Run by Blender: blender -b --python blender_import.py -- FILE.glb|FILE.bvh BONES
# Imports the glb (or BVH) and checks the armature's bone count, that a
# skinned mesh came with a glb, and that the animation spans the clip's frames.
import builtins
import sys

import numpy

# Debian 12's Blender 3.4 has two distro bugs (README, "Blender"): its glTF
# add-on uses np.bool, gone in numpy 1.24, and its BVH add-on opens files
# with mode 'rU', gone in Python 3.11. The same shims a user applies:
if not hasattr(numpy, "bool"):
    numpy.bool = bool
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", "") if isinstance(mode, str) else mode, *args, **kwargs)


builtins.open = _open_without_u

import bpy  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
path, want_bones = args[0], int(args[1])
bpy.ops.wm.read_factory_settings(use_empty=True)
if path.lower().endswith(".bvh"):
    bpy.ops.import_anim.bvh(filepath=path)
else:
    bpy.ops.import_scene.gltf(filepath=path)
arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
assert len(arms) == 1, f"expected one armature, got {len(arms)}"
bones = len(arms[0].data.bones)
assert bones == want_bones, f"expected {want_bones} bones, got {bones}"
if not path.lower().endswith(".bvh"):
    assert meshes and any(m.find_armature() for m in meshes), "no skinned mesh"
assert bpy.data.actions, "no animation imported"
first, last = min(a.frame_range[0] for a in bpy.data.actions), max(a.frame_range[1] for a in bpy.data.actions)
assert last - first >= 60, f"animation spans only frames {first}..{last}"
print(f"blender import ok: {bones} bones, {len(meshes)} mesh(es), frames {first:.0f}..{last:.0f}")
