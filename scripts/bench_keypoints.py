"""Speed of the mesh operators, the scale space and the detectors, in one run; prints one JSON line.

On the Stanford bunny (pymeshlab wheel; else a 40,962-vertex noisy icosphere) it times, per
operator, ``laplacian`` + the default scale space (object units, 14 levels on the bunny; warm-started
CG) + DoG keypoints (``<kind>_pipeline_s``, targets: cotangent and umbrella < 1 s, mesh < 5 s, mesh_geodesic < 60 s;
the mesh pipeline on the seed's ladder, 4 octaves from one edge, and the ratio of the two),
Harris3D (PCL semantics, radius 6 mean edges) and the Sipiran-Bustos version, and the
cotangent build against ``igl.cotmatrix`` on the same mesh (``cotangent_vs_libigl``, target
<= 2). On a 163,842-vertex icosphere, in a child process, the Euclidean mesh LBO build
(``mesh_164k_s``) and that child's peak resident memory (``mesh_164k_peak_gib``, target <= 4),
and the default cotangent scale space there (``scale_space_164k_s``).

    python scripts/bench_keypoints.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np
import trimesh

from prlearn.keypoints import ScaleSpaceConfig, build_scale_space, dog_extrema, harris3d, harris3d_mesh
from prlearn.mesh import KINDS, clean_mesh, laplacian, mean_curvature, mean_edge_length, surface_radius
from prlearn.mesh.operators import cotangent_stiffness
from prlearn.mesh.samples import bunny_path, stanford_bunny


def best_of(fn, repeats: int) -> float:
    """Fastest of ``repeats`` runs, seconds (the least disturbed by other load)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def test_mesh() -> tuple[str, np.ndarray, np.ndarray]:
    if bunny_path() is not None:
        v, f = stanford_bunny()
        name = "bunny"
    else:
        m = trimesh.creation.icosphere(subdivisions=6)
        v = m.vertices * (1 + 0.02 * np.random.default_rng(0).normal(size=(len(m.vertices), 1)))
        f, name = m.faces, "noisy icosphere"
    v, f, _ = clean_mesh(v, f)
    return name, v, f


def pipeline(v, f, kind: str, ladder: ScaleSpaceConfig = ScaleSpaceConfig()) -> int:
    stiffness, mass = laplacian(v, f, kind)
    times = ladder.times(mean_edge_length(v, f), surface_radius(v, f))
    space = build_scale_space(stiffness, mass, mean_curvature(v, f), times)
    return len(dog_extrema(space, f)[0])


LARGE_CHILD = """
import json, resource, time, trimesh
from prlearn.mesh import laplacian, mean_curvature, mean_edge_length, surface_radius
from prlearn.keypoints import ScaleSpaceConfig, build_scale_space
m = trimesh.creation.icosphere(subdivisions=7)
v, f = m.vertices, m.faces
t = time.perf_counter(); laplacian(v, f, "mesh"); mesh_s = time.perf_counter() - t
L, M = laplacian(v, f, "cotangent")
t = time.perf_counter()
times = ScaleSpaceConfig().times(mean_edge_length(v, f), surface_radius(v, f))
build_scale_space(L, M, mean_curvature(v, f) + 0.01 * v[:, 0], times)
print(json.dumps({"vertices": len(v), "mesh_s": mesh_s, "scale_space_s": time.perf_counter() - t,
                  "peak_gib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    name, v, f = test_mesh()
    out = {"mesh": name, "vertices": len(v)}
    for kind in KINDS:
        out[f"{kind}_pipeline_s"] = round(best_of(lambda kind=kind: pipeline(v, f, kind), 1 if "mesh" in kind else args.repeats), 3)
    seed_ladder = best_of(lambda: pipeline(v, f, "mesh", ScaleSpaceConfig(octaves=4)), 1)
    out.update(mesh_seed_ladder_pipeline_s=round(seed_ladder, 3),
               mesh_ladder_vs_seed_ladder=round(out["mesh_pipeline_s"] / seed_ladder, 2))
    edge = mean_edge_length(v, f)
    out["harris3d_s"] = round(best_of(lambda: harris3d(v, f, 6 * edge), args.repeats), 3)
    out["harris3d_mesh_s"] = round(best_of(lambda: harris3d_mesh(v, f), args.repeats), 3)
    ours = best_of(lambda: cotangent_stiffness(v, f), args.repeats * 3)
    try:
        import igl

        theirs = best_of(lambda: igl.cotmatrix(v, f), args.repeats * 3)
        out.update(cotangent_s=round(ours, 4), libigl_cotmatrix_s=round(theirs, 4),
                   cotangent_vs_libigl=round(ours / theirs, 2))
    except ImportError:
        out.update(cotangent_s=round(ours, 4), libigl_cotmatrix_s=None, cotangent_vs_libigl=None)
    child = subprocess.run([sys.executable, "-c", LARGE_CHILD], capture_output=True, text=True, check=True)
    large = json.loads(child.stdout.strip().splitlines()[-1])
    out.update(mesh_164k_s=round(large["mesh_s"], 2), scale_space_164k_s=round(large["scale_space_s"], 2),
               mesh_164k_peak_gib=round(large["peak_gib"], 2), large_vertices=large["vertices"])
    out["peak_rss_gib"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20, 2)
    out["machine"] = {"cpus": os.cpu_count(), "platform": platform.platform(), "python": sys.version.split()[0]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
