"""Tracking rate per step at the seed's camera geometry, features in a region of interest against the whole frame.

Renders ``--frames`` frames of Test I (the approach from 10 m, ``--width`` px, the pose
experiment's sensor), then tracks them with each model (manual, and Harris3D when
``--harris`` is given: Harris3D on the 42k-vertex mesh, reduced to its detectable points as ``scripts/pose.py``
does by default, adds to the set-up time) three times: with the default region of
interest around the predicted target and the render-and-compare check
(:mod:`prlearn.pose.appearance`), with the check off (``tracker.min_appearance`` null), and
with ``tracker.roi_margin`` null (the whole frame). Rendering the frames is excluded; the
check's own renders are its step. Prints one JSON line: per model and setting, the median
milliseconds of each step (features, matching, PnP, appearance check, re-acquisition), their
sum and the frames per second it allows, lost frames, the region's speed-up over the whole
frame and the check's share of the time.

    python scripts/bench_pose.py [--width 1024] [--frames 30] [--harris]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from prlearn.files import read_png
from prlearn.pose.appearance import AppearanceCheck
from prlearn.pose.detectability import DetectabilityConfig, detections, reduced_model
from prlearn.pose.features import FeatureConfig
from prlearn.pose.keyfeatures import harris_model, manual_model
from prlearn.pose.scenario import FRAME_SENSOR, TESTS, CameraConfig, ScenarioConfig, ground_truth, range_span, render_sequence
from prlearn.pose.target import deos_like_target
from prlearn.pose.tracker import Tracker, TrackerConfig, Visibility, perturbed
from prlearn.render.scene import object_scene
from prlearn.render.variant import use_variant

STEPS = ("features_s", "matching_s", "pnp_s", "appearance_s", "reacquire_s")


def timings(model, camera, visibility, truth, images, config: TrackerConfig, appearance: AppearanceCheck) -> dict:
    tracker = Tracker(model, camera, visibility, config, appearance=appearance)
    tracker.start(*perturbed(truth.r_cam_obj[0], truth.t_cam[0], config, np.random.default_rng(0)))
    results = [tracker.step(image, sun) for image, sun in zip(images, truth.sun_cam)]
    steady = results[1:]  # frame 0 searches the whole frame by design
    per_step = {s.removesuffix("_s") + "_ms": round(1000 * float(np.median([r.times[s] for r in steady])), 2)
                for s in STEPS}
    total = float(np.median([sum(r.times[s] for s in STEPS) for r in steady]))
    return {**per_step, "total_ms": round(1000 * total, 2), "frames_per_s": round(1 / total, 1),
            "lost": sum(r.lost for r in results)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1024)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--harris", action="store_true")
    args = parser.parse_args()

    variant = use_variant("auto")
    target, geometry = deos_like_target(0.025)
    camera = CameraConfig(render_width=args.width).camera()
    truth = ground_truth(ScenarioConfig("approach", duration_s=args.frames - 1.0))
    visibility = Visibility(object_scene(target), TrackerConfig().occlusion_tolerance_m)
    models = [manual_model(geometry)]
    if args.harris:  # the pose experiment's default model: the points detected on renders over both tests' ranges
        harris, config = harris_model(target.mesh.vertices, target.mesh.faces), DetectabilityConfig()
        found = detections(harris.points, target, camera, visibility, FRAME_SENSOR, FeatureConfig(), config,
                           range_span([ScenarioConfig(t) for t in TESTS]), TrackerConfig().gate_px, 4, variant)
        models.append(reduced_model(harris, found, config)[0])
    with tempfile.TemporaryDirectory() as tmp:
        rows = render_sequence(target, camera, truth, Path(tmp), 4, variant, progress=False)
        images = [read_png(Path(tmp) / r["file"]) for r in rows]
    appearance = AppearanceCheck(target, camera, variant)
    report = {}
    for model in models:
        roi = timings(model, camera, visibility, truth, images, TrackerConfig(), appearance)
        unchecked = timings(model, camera, visibility, truth, images, replace(TrackerConfig(), min_appearance=None),
                            appearance)
        whole = timings(model, camera, visibility, truth, images, replace(TrackerConfig(), roi_margin=None), appearance)
        report[model.name] = {"roi": roi, "roi_no_appearance_check": unchecked, "whole_frame": whole,
                              "features_speedup": round(whole["features_ms"] / roi["features_ms"], 1),
                              "total_speedup": round(whole["total_ms"] / roi["total_ms"], 1),
                              "appearance_share": round(roi["appearance_ms"] / roi["total_ms"], 3)}
    print(json.dumps({"benchmark": "pose", "width_px": args.width, "frames": args.frames, "variant": variant,
                      "models": report, "points": {m.name: len(m.points) for m in models},
                      "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                                  "python": sys.version.split()[0]}}))


if __name__ == "__main__":
    main()
