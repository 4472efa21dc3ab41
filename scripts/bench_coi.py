"""Run-time cost of the COI toolkit for flight-like use, in one run; prints one JSON line.

``closed_form_per_s``: sphere offsets per second (Lommel-Seeliger, vectorised over 10^6
phases); ``perspective_ms``: one exact finite-range offset (quadrature, default nodes);
``measure_us``: :func:`prlearn.coi.center_of_intensity` on a 64 x 64 noisy blob (background,
threshold, blob labelling, covariance) and ``measure_vs_plain_centroid``: its cost over a
plain intensity-weighted centroid of the same image; ``correct_per_s``: vectorised
corrections per second; ``table_lookup_us``: one interpolated lookup in a 1024-attitude
box table; ``raycast_ms``: one 256 x 256 primitive cast + offsets at 36 phases.

    python scripts/bench_coi.py [--repeats 200]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

from prlearn.coi import Box, OffsetTable, center_of_intensity, centroid_offset, correct, perspective_offset
from prlearn.coi.primitives import cast, samples_offsets
from prlearn.geometry import random_rotations


def per_call(fn, repeats: int) -> float:
    """Median seconds per call over ``repeats`` calls after one warm-up."""
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def blob(rng: np.random.Generator) -> np.ndarray:
    v, u = np.mgrid[:64, :64]
    image = 100 + 3000 * np.exp(-((u - 30.4) ** 2 + (v - 33.1) ** 2) / (2 * 4.0**2))
    return image + rng.normal(0, 5.0, image.shape)


def plain_centroid(image: np.ndarray) -> np.ndarray:
    total = image.sum()
    return np.array([image.sum(axis=0) @ np.arange(image.shape[1]), image.sum(axis=1) @ np.arange(image.shape[0])]) / total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    phases = rng.uniform(0, np.radians(179), 1_000_000)
    closed = per_call(lambda: centroid_offset(phases, "lommel_seeliger"), 5)
    perspective = per_call(lambda: perspective_offset(np.radians(70.0), 200.0, "lambert"), 20)
    image = blob(rng)
    measure = per_call(lambda: center_of_intensity(image), args.repeats)
    plain = per_call(lambda: plain_centroid(image), args.repeats)
    coi = rng.normal(size=(100_000, 2))
    sun = rng.normal(size=(100_000, 2))
    corrections = per_call(lambda: correct(coi, sun, 10.0, phases[:100_000], "lambert"), 5)
    table = OffsetTable.build(Box(), "lambert", np.radians(np.arange(0, 176, 5.0)), 1024, resolution=64)
    attitude = random_rotations(rng, 1)[0]
    lookup = per_call(lambda: table.lookup(np.radians(47.0), attitude), args.repeats)
    raycast = per_call(lambda: samples_offsets(cast(Box(), attitude, 256), np.radians(np.arange(0, 176, 5.0)),
                                               "lambert", strict=False), 10)
    print(json.dumps({
        "closed_form_per_s": round(1e6 / closed),
        "perspective_ms": round(1e3 * perspective, 2),
        "measure_us": round(1e6 * measure, 1),
        "measure_vs_plain_centroid": round(measure / plain, 1),
        "correct_per_s": round(1e5 / corrections),
        "table_lookup_us": round(1e6 * lookup, 1),
        "raycast_ms": round(1e3 * raycast, 1),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": sys.version.split()[0]},
    }))


if __name__ == "__main__":
    main()
