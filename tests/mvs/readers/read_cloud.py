"""Reads a satstereo cloud.ply with Open3D and meshio, as their users do, and prints what each
sees as one JSON object: {"open3d": {...}, "meshio": {...}}, each with the points' coordinates and
every per-point field the reader kept."""
import json
import sys

import meshio
import open3d as o3d

path = sys.argv[1]
o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
out = {}

cloud = o3d.t.io.read_point_cloud(path)
fields = {}
for name in ["scalar_label", "scalar_confidence", "intensity", "scalar_residual", "scalar_pair"]:
    if name in cloud.point:
        fields[name.removeprefix("scalar_")] = cloud.point[name].numpy().reshape(-1).tolist()
out["open3d"] = {"xyz": cloud.point["positions"].numpy().tolist(), "fields": fields}

mesh = meshio.read(path)
out["meshio"] = {
    "xyz": mesh.points.tolist(),
    "fields": {name.removeprefix("scalar_"): values.reshape(-1).tolist() for name, values in mesh.point_data.items()},
}
print(json.dumps(out))
