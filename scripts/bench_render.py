"""Render throughput: the batched renderer against one ``mi.render`` per image, in one run.

Prints one JSON line: ``images_per_s`` (batched, whole catalog, 64 x 64, 16 spp, extents
8-48 px, phases 0-138 deg), ``per_image_images_per_s`` (Mitsuba's direct integrator,
one call per image, same views), their ``ratio``, the end-to-end dataset writer rate
(sensor stages and PNG writes included) and the peak resident memory.

    python scripts/bench_render.py [--views-per-object 256] [--baseline-views-per-object 12]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _views(catalog, camera, n, seed):
    from prlearn.render.views import ViewBatch, ViewSampling, sample_view

    rng = np.random.default_rng(seed)
    sampling = ViewSampling((0.0, 138.0), (8.0, 48.0))
    return {o.name: ViewBatch.concatenate([sample_view(rng, i, sampling, camera, o.bounding_radius_m)
                                           for i in range(n)]) for o in catalog}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views-per-object", type=int, default=256)
    parser.add_argument("--baseline-views-per-object", type=int, default=12)
    parser.add_argument("--batch-size", type=int, default=128)
    parser.add_argument("--dataset-images-per-object-per-bin", type=int, default=20)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--variant", default="auto")
    args = parser.parse_args()

    from prlearn.catalog import load_catalog
    from prlearn.geometry.camera import PinholeCamera
    from prlearn.render import DatasetSpec, render_dataset, use_variant
    from prlearn.render.dataset import make_renderer
    from prlearn.render.reference import ReferenceRenderer

    variant = use_variant(args.variant)
    camera, catalog = PinholeCamera(), load_catalog()
    views = _views(catalog, camera, args.views_per_object, 0)
    renderers = {o.name: make_renderer(o, camera, args.spp, variant) for o in catalog}
    for o in catalog:  # compile kernels outside the timing, as a long job amortises them
        renderers[o.name](views[o.name][: args.batch_size])
    start = time.perf_counter()
    for o in catalog:
        v = views[o.name]
        for k in range(0, len(v), args.batch_size):
            renderers[o.name](v[k:k + args.batch_size])
    batched = len(catalog) * args.views_per_object / (time.perf_counter() - start)

    baseline = {o.name: ReferenceRenderer(o, camera, args.spp, with_coverage=False) for o in catalog}
    for o in catalog:
        baseline[o.name].render(views[o.name][:1])
    start = time.perf_counter()
    for o in catalog:
        baseline[o.name].render(views[o.name][: args.baseline_views_per_object])
    per_image = len(catalog) * args.baseline_views_per_object / (time.perf_counter() - start)

    with tempfile.TemporaryDirectory() as tmp:
        spec = DatasetSpec(name="bench", root=Path(tmp), images_per_object_per_bin=args.dataset_images_per_object_per_bin,
                           spp=args.spp, variant=variant, batch_size=args.batch_size)
        start = time.perf_counter()
        report = render_dataset(spec, progress=False)
        dataset_rate = report.rendered / (time.perf_counter() - start)

    print(json.dumps({
        "benchmark": "render",
        "variant": variant,
        "resolution": [camera.width, camera.height],
        "spp": args.spp,
        "images_per_s": round(batched, 1),
        "per_image_images_per_s": round(per_image, 1),
        "ratio": round(batched / per_image, 2),
        "dataset_images_per_s": round(dataset_rate, 1),
        "dataset_images": report.rendered,
        "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": sys.version.split()[0]},
    }))


if __name__ == "__main__":
    main()
