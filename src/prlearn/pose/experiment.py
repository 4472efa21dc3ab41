"""The whole seed 001 experiment: render both tests, track every key-feature model, evaluate, write the outputs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from tqdm import tqdm

from prlearn.files import atomic_write_text, read_csv, read_png, write_csv, write_json
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import quat_to_matrix
from prlearn.pose.appearance import AppearanceCheck, AppearanceConfig
from prlearn.pose.evaluation import frame_errors, summarise
from prlearn.pose.features import FeatureConfig
from prlearn.pose.keyfeatures import KeyFeatureModel
from prlearn.pose.scenario import ScenarioConfig, ground_truth, render_sequence
from prlearn.pose.tracker import Tracker, TrackerConfig, Visibility, perturbed
from prlearn.render.scene import object_scene
from prlearn.render.variant import use_variant
from prlearn.viz.pose import plot_errors

FRAME_COLUMNS = ["model", "test", "frame", "time_s", "range_m", "azimuth_deg", "err_x", "err_y", "err_z", "angle_deg",
                 "range_err", "within_1pct", "matches", "inliers", "appearance", "lost", "reacquired", "truth_reset",
                 "features_s", "matching_s", "pnp_s", "appearance_s", "reacquire_s"]
SUMMARY_COLUMNS = ["model", "test", "frames", "lost", "reacquired", "truth_resets", "within_1pct", "median_angle_deg",
                   "median_position_m", "median_position_pct", "features_ms", "matching_ms", "pnp_ms", "appearance_ms",
                   "reacquire_ms", "angle_position_correlation", "angle_position_correlation_max_lag"]


def ensure_frames(target, camera: PinholeCamera, scenario: ScenarioConfig, folder: Path, spp: int, variant: str,
                  progress: bool) -> list[dict]:
    """The rendered sequence in ``folder`` (rendered unless its poses.csv already lists every frame)."""
    poses = folder / "poses.csv"
    expected = len(scenario.times())
    if poses.is_file():
        rows = read_csv(poses)
        if len(rows) == expected and all((folder / r["file"]).is_file() for r in rows):
            return rows
    return render_sequence(target, camera, ground_truth(scenario), folder, spp, variant, progress=progress)


def track(model: KeyFeatureModel, frames: list[dict], folder: Path, camera: PinholeCamera, visibility: Visibility,
          scenario: ScenarioConfig, tracker: TrackerConfig, features: FeatureConfig, progress: bool,
          appearance: AppearanceCheck | None = None) -> list[dict]:
    """Per-frame result rows of one model on one rendered sequence.

    The truth reaches the tracker once, as frame 0's prior (perturbed by ``init_rotation_deg``
    and ``init_position_fraction``); the diagnostic ``truth_resets`` also restarts it from the
    perturbed truth after every lost frame, and each such use is a row's ``truth_reset``.
    """
    azimuth = scenario.range_and_azimuth(np.array([float(f["time_s"]) for f in frames]))[1]
    tr = Tracker(model, camera, visibility, tracker, features, appearance)
    rng = np.random.default_rng(tracker.seed)
    rows, lost = [], False
    for f, az in tqdm(list(zip(frames, azimuth)), desc=f"track {model.name} {scenario.test}", disable=not progress):
        r_true = quat_to_matrix(np.array([float(f[k]) for k in ("q_w", "q_x", "q_y", "q_z")]))
        t_true = np.array([float(f[k]) for k in ("t_x", "t_y", "t_z")])
        reset = bool(rows) and lost and tracker.truth_resets
        if not rows or reset:
            tr.start(*perturbed(r_true, t_true, tracker, rng))
        sun_cam = np.array([float(f[k]) for k in ("sun_x", "sun_y", "sun_z")])  # known in flight: attitude + ephemeris
        result = tr.step(read_png(folder / f["file"]), sun_cam)
        lost = result.lost
        rows.append({"model": model.name, "test": scenario.test, "frame": int(f["frame"]),
                     "time_s": float(f["time_s"]), "range_m": float(f["range_m"]), "azimuth_deg": float(az),
                     **frame_errors(result.r_cam_obj, result.t_cam, r_true, t_true), "matches": result.matches,
                     "inliers": result.inliers, "appearance": result.appearance, "lost": result.lost,
                     "reacquired": result.reacquired, "truth_reset": reset, **result.times})
    return rows


def markdown_table(summary: list[dict]) -> str:
    """The seed's Table 2: share of range estimates within 1 % of range, per model and test, and in total."""
    tests = [t for t in ("approach", "flyaround", "total") if any(s["test"] == t for s in summary)]
    lines = ["| model | " + " | ".join(tests) + " |", "| --- |" + " --- |" * len(tests)]
    for model in dict.fromkeys(s["model"] for s in summary):
        cells = []
        for t in tests:
            s = next(x for x in summary if x["model"] == model and x["test"] == t)
            resets = f", {s['truth_resets']} truth resets" if s["truth_resets"] else ""
            cells.append(f"{s['within_1pct']:.1f} % ({s['lost']} lost, {s['reacquired']} re-acquired / {s['frames']}"
                         f"{resets})")
        lines.append(f"| {model} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run_experiment(target, models: list[KeyFeatureModel], scenarios: list[ScenarioConfig], camera: PinholeCamera,
                   out: Path, tracker: TrackerConfig, features: FeatureConfig, spp: int = 4, variant: str = "auto",
                   progress: bool = True, appearance_config: AppearanceConfig = AppearanceConfig()) -> dict:
    """Render, track and evaluate; writes frames.csv, summary.csv, summary.md, plots and report.json into ``out``."""
    variant = use_variant(variant)
    appearance = (AppearanceCheck(target, camera, variant, appearance_config) if tracker.min_appearance is not None
                  else None)
    all_rows, summary = [], []
    for scenario in scenarios:
        folder = out / scenario.test
        frames = ensure_frames(target, camera, scenario, folder, spp, variant, progress)
        visibility = Visibility(object_scene(target), tracker.occlusion_tolerance_m)
        for model in models:
            rows = track(model, frames, folder, camera, visibility, scenario, tracker, features, progress, appearance)
            all_rows += rows
            summary.append({"model": model.name, "test": scenario.test, **summarise(rows)})
            x_key, x_label = ("range_m", "range (m)") if scenario.test == "approach" else ("time_s", "time (s)")
            plot_errors(rows, x_key, x_label, out / f"errors_{model.name}_{scenario.test}.png",
                        f"{model.name}, {scenario.test}: moving average (20 frames) over moving min-max band")
    for model in models:
        rows = [r for r in all_rows if r["model"] == model.name]
        summary.append({"model": model.name, "test": "total", **summarise(rows)})
    write_csv(out / "frames.csv", all_rows, FRAME_COLUMNS)
    write_csv(out / "summary.csv", summary, SUMMARY_COLUMNS)
    table = markdown_table(summary)
    atomic_write_text(out / "summary.md", table)
    for model in models:
        model.save(out / f"model_{model.name}.csv")
    report = {"camera": dataclasses.asdict(camera), "models": {m.name: len(m.points) for m in models},
              "summary": summary, "table": table}
    write_json(out / "report.json", report)
    return report
