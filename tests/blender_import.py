# Run by Blender: blender -b --python blender_import.py -- FILE.glb BONES
# Imports the glb and checks the armature's bone count, that a skinned mesh
# came with it, and that the animation spans the clip's frames.
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
path, want_bones = args[0], int(args[1])
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
assert len(arms) == 1, f"expected one armature, got {len(arms)}"
bones = len(arms[0].data.bones)
assert bones == want_bones, f"expected {want_bones} bones, got {bones}"
assert meshes and any(m.find_armature() for m in meshes), "no skinned mesh"
assert bpy.data.actions, "no animation imported"
first, last = min(a.frame_range[0] for a in bpy.data.actions), max(a.frame_range[1] for a in bpy.data.actions)
assert last - first >= 60, f"animation spans only frames {first}..{last}"
print(f"blender import ok: {bones} bones, {len(meshes)} mesh(es), frames {first:.0f}..{last:.0f}")
