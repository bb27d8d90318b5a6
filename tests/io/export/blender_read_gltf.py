# Run by scene_export_test.cc as
#   blender -b --factory-startup -noaudio --python THIS -- FILE.glb
# Imports the file with Blender's own glTF importer (independent of
# assimp) and prints one line "VANTAGE_JSON [...]": every object's name,
# type, parent and, for meshes, vertex, edge and face counts and whether it
# has a colour attribute.
import json
import sys

import bpy
import numpy

# Blender 3.4's glTF importer still uses numpy.bool, which numpy 1.24
# (Debian 12's) removed; without the alias every import fails.
if not hasattr(numpy, 'bool'):
    numpy.bool = bool

path = sys.argv[sys.argv.index('--') + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
objects = []
for o in bpy.data.objects:
    entry = {'name': o.name, 'type': o.type,
             'parent': o.parent.name if o.parent else None}
    if o.type == 'MESH':
        entry.update(vertices=len(o.data.vertices), edges=len(o.data.edges),
                     faces=len(o.data.polygons),
                     colours=len(o.data.color_attributes) > 0)
    objects.append(entry)
print('VANTAGE_JSON ' + json.dumps(objects))
