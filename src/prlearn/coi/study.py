"""Catalog study: the bearing error of raw, sphere-corrected and per-object-corrected COIs on rendered datasets.

For every image of a dataset (both sensor settings) the COI is measured from the stored
16-bit image (:func:`prlearn.coi.center_of_intensity`) and compared with the true centre
(the projected centre of mass, ``center_u, center_v`` in the manifest). Centre estimates:

- ``raw``: the COI itself.
- ``sphere``: :func:`prlearn.coi.correct` with the object's equivalent sphere, radius
  r_eq = sqrt(S / 4 pi) (S the mesh area: by Cauchy's formula a convex body's mean
  projected area is S / 4, so this sphere has the same mean silhouette area), and the law
  of its material (asteroids: Lommel-Seeliger regolith; satellites: Lambert).
- ``object_curve``: a per-object, attitude-unknown correction: the COI offset in units of
  the r_eq apparent radius, along and across the sun's image direction, as a function of
  phase angle (medians in ``curve_bin_deg`` bins, interpolated), fitted on the train and
  val splits and applied to the test split.
- ``object_attitude``: per object with the attitude known (as in a tracking filter): the
  mean normalised offset vector of the ``k`` training views nearest in attitude (in the
  sun frame) among those within ``attitude_window_deg`` of phase.

Errors are reported in pixels and microradians (angle between the estimated and the true
lines of sight, pinhole camera of the dataset), by kind, object, phase bin, extent band
and sensor.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from prlearn.catalog import load_catalog
from prlearn.coi.correction import angle_between, bearing, correct
from prlearn.coi.measure import center_of_intensity
from prlearn.errors import PrlearnError, require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import matrix_to_quat, quat_to_matrix, rotation_about_axis
from prlearn.render.store import StoredDataset

log = logging.getLogger(__name__)

METHODS = ("raw", "sphere", "object_curve", "object_attitude")
#: Reflectance law of the equivalent sphere per object kind (the catalog's dominant materials).
KIND_LAW = {"asteroid": "lommel_seeliger", "satellite": "lambert"}


@dataclass(frozen=True)
class StudyConfig:
    """Settings of the catalog study (``conf/coi_bias.yaml``)."""

    sensors: tuple[str, ...] = ("crisp", "blurry")
    threshold_sigma: float = 3.0  # blob pixels: above background + 3 sigma (border median / MAD) ...
    grow_px: int = 2  # ... grown by 2 px to keep the PSF wings
    curve_bin_deg: float = 5.0  # per-object phase curve: medians in 5-deg bins
    attitude_neighbours: int = 5  # per-object, attitude known: mean of the 5 nearest training attitudes ...
    attitude_window_deg: float = 6.0  # ... within +-6 deg of phase
    extent_bands_px: tuple[float, ...] = (8.0, 16.0, 32.0, 48.0)

    def __post_init__(self) -> None:
        require(len(self.sensors) >= 1, "study.sensors: name at least one sensor setting of the dataset")
        require(self.threshold_sigma > 0, f"study.threshold_sigma: must be > 0, got {self.threshold_sigma}")
        require(self.grow_px >= 0, f"study.grow_px: must be >= 0, got {self.grow_px}")
        require(self.curve_bin_deg > 0, f"study.curve_bin_deg: must be > 0, got {self.curve_bin_deg}")
        require(self.attitude_neighbours >= 1, f"study.attitude_neighbours: must be >= 1, got {self.attitude_neighbours}")
        require(self.attitude_window_deg > 0, f"study.attitude_window_deg: must be > 0, got {self.attitude_window_deg}")
        bands = self.extent_bands_px
        require(len(bands) >= 2 and all(a < b for a, b in zip(bands[:-1], bands[1:])),
                f"study.extent_bands_px: need at least two increasing band edges, got {list(bands)}")


@dataclass
class Measurements:
    """Per image x sensor columns (numpy arrays) of a dataset: geometry, truth and the measured COI."""

    columns: dict[str, np.ndarray]

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __len__(self) -> int:
        return len(self.columns["phase_deg"])

    def subset(self, mask: np.ndarray) -> Measurements:
        return Measurements({k: v[mask] for k, v in self.columns.items()})


def equivalent_radii(store: StoredDataset) -> dict[str, float]:
    """r_eq = sqrt(S / 4 pi) in metres for each object of the dataset's catalog."""
    return {obj.name: float(np.sqrt(obj.mesh.area / (4 * np.pi))) for obj in load_catalog(store.config.get("catalog_path"))}


#: Manifest columns the study carries per measurement: text, then numbers.
_TEXT = ("object", "kind", "split")
_NUMBERS = ("bin", "phase_deg", "extent_px", "range_m", "center_u", "center_v", "sun_u", "sun_v",
            "q_w", "q_x", "q_y", "q_z")


def measure_dataset(dataset: Path, config: StudyConfig, progress: bool = True) -> Measurements:
    """Measure the COI of every image of ``dataset`` for each sensor of ``config``; a dark image is skipped."""
    store = StoredDataset.open(dataset)
    manifest = store.manifest
    radii = equivalent_radii(store)
    camera = store.camera()
    out: dict[str, list] = {k: [] for k in (*_TEXT, "sensor", *_NUMBERS, "coi_u", "coi_v", "sigma_px", "r_eq_px")}
    skipped = 0
    for sensor in config.sensors:
        store.require_sensor(sensor, "study.sensors")
        for i in tqdm(range(len(manifest)), desc=f"COI {sensor}", disable=not progress):
            try:
                m = center_of_intensity(store.read(sensor, manifest["file"][i]),
                                        threshold_sigma=config.threshold_sigma, grow_px=config.grow_px)
            except PrlearnError:
                skipped += 1
                continue
            for key in _TEXT:
                out[key].append(str(manifest[key][i]))
            for key in _NUMBERS:
                out[key].append(float(manifest[key][i]))
            out["sensor"].append(sensor)
            out["coi_u"].append(m.uv[0])
            out["coi_v"].append(m.uv[1])
            out["sigma_px"].append(float(np.sqrt(np.trace(m.covariance))))
            out["r_eq_px"].append(float(camera.extent_px(radii[out["object"][-1]], float(manifest["range_m"][i]))) / 2)
    if skipped:
        log.info("COI study: %d images with nothing above the threshold were skipped", skipped)
    return Measurements({k: np.asarray(v) for k, v in out.items()})


def _sun_axes(m: Measurements) -> tuple[np.ndarray, np.ndarray]:
    along = np.stack([m["sun_u"], m["sun_v"]], axis=1)
    along /= np.maximum(np.linalg.norm(along, axis=1, keepdims=True), 1e-300)
    return along, np.stack([-along[:, 1], along[:, 0]], axis=1)


def normalised_offsets(m: Measurements) -> np.ndarray:
    """COI minus true centre in r_eq apparent radii, as (along-sun, cross-sun) [N, 2]."""
    along, across = _sun_axes(m)
    d = (np.stack([m["coi_u"], m["coi_v"]], 1) - np.stack([m["center_u"], m["center_v"]], 1)) / m["r_eq_px"][:, None]
    return np.stack([np.sum(d * along, 1), np.sum(d * across, 1)], axis=1)


def _from_normalised(m: Measurements, offsets: np.ndarray) -> np.ndarray:
    along, across = _sun_axes(m)
    shift = (offsets[:, :1] * along + offsets[:, 1:] * across) * m["r_eq_px"][:, None]
    return np.stack([m["coi_u"], m["coi_v"]], 1) - shift


def fit_curve(train: Measurements, bin_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Phase-bin centres [B] and median normalised offsets [B, 2] of one object's training views."""
    edges = np.arange(0.0, 180.0 + bin_deg, bin_deg)
    index = np.digitize(train["phase_deg"], edges) - 1
    offsets = normalised_offsets(train)
    keep = [b for b in np.unique(index) if np.sum(index == b) >= 5]
    require(len(keep) >= 1, "object_curve: too few training views to fit a phase curve")
    centres = np.array([np.median(train["phase_deg"][index == b]) for b in keep])
    return centres, np.array([np.median(offsets[index == b], axis=0) for b in keep])


def _sun_frame_quats(m: Measurements) -> np.ndarray:
    theta = np.arctan2(m["sun_v"], m["sun_u"])
    to_sun = rotation_about_axis(np.array([0.0, 0.0, 1.0]), -theta)
    r = quat_to_matrix(np.stack([m["q_w"], m["q_x"], m["q_y"], m["q_z"]], 1))
    return matrix_to_quat(to_sun @ r)


def attitude_neighbour_offsets(train: Measurements, test: Measurements, k: int, window_deg: float) -> np.ndarray:
    """Mean normalised offsets [N, 2] of the ``k`` training views nearest in sun-frame attitude, within a phase window."""
    q_train, q_test = _sun_frame_quats(train), _sun_frame_quats(test)
    offsets = normalised_offsets(train)
    out = np.empty((len(test), 2))
    for i in range(len(test)):
        near = np.flatnonzero(np.abs(train["phase_deg"] - test["phase_deg"][i]) <= window_deg)
        near = near if len(near) >= k else np.argsort(np.abs(train["phase_deg"] - test["phase_deg"][i]))[:k]
        closeness = np.abs(q_train[near] @ q_test[i])
        out[i] = offsets[near[np.argsort(-closeness)[:k]]].mean(axis=0)
    return out


def estimate_centres(fit: Measurements, test: Measurements, config: StudyConfig) -> dict[str, np.ndarray]:
    """Centre estimates [N, 2] (pixels) of every method for ``test``, corrections fitted per object on ``fit``."""
    coi = np.stack([test["coi_u"], test["coi_v"]], 1)
    sun = np.stack([test["sun_u"], test["sun_v"]], 1)
    law = np.array([KIND_LAW[k] for k in test["kind"]])
    sphere = np.empty_like(coi)
    for name in np.unique(law):
        rows = law == name
        sphere[rows] = correct(coi[rows], sun[rows], test["r_eq_px"][rows], np.radians(test["phase_deg"][rows]), name)
    curve, attitude = np.empty_like(coi), np.empty_like(coi)
    for obj in np.unique(test["object"]):
        rows = test["object"] == obj
        train = fit.subset(fit["object"] == obj)
        centres, medians = fit_curve(train, config.curve_bin_deg)
        part = test.subset(rows)
        offsets = np.stack([np.interp(part["phase_deg"], centres, medians[:, c]) for c in range(2)], 1)
        curve[rows] = _from_normalised(part, offsets)
        attitude[rows] = _from_normalised(part, attitude_neighbour_offsets(
            train, part, config.attitude_neighbours, config.attitude_window_deg))
    return {"raw": coi, "sphere": sphere, "object_curve": curve, "object_attitude": attitude}


def bearing_errors(camera: PinholeCamera, test: Measurements, estimates: dict[str, np.ndarray]) -> dict:
    """Per method: error in pixels [N], in microradians [N] and the signed along-sun residual in pixels [N]."""
    truth = np.stack([test["center_u"], test["center_v"]], 1)
    truth_ray = bearing(camera, truth)
    along, _ = _sun_axes(test)
    return {method: {"px": np.linalg.norm(est - truth, axis=1),
                     "urad": 1e6 * angle_between(bearing(camera, est), truth_ray),
                     "along_px": np.sum((est - truth) * along, axis=1)}
            for method, est in estimates.items()}


def _band_labels(extent: np.ndarray, bands: tuple[float, ...]) -> np.ndarray:
    index = np.clip(np.digitize(extent, bands) - 1, 0, len(bands) - 2)
    return np.array([f"{bands[i]:g}-{bands[i + 1]:g}" for i in index])


def summarise(test: Measurements, errors: dict, config: StudyConfig) -> list[dict]:
    """Rows of mean/median/p90 error (px, urad) and mean along-sun residual per group x method."""
    groups = {
        "kind": test["kind"],
        "kind_bin": np.char.add(test["kind"], np.char.add(" bin ", test["bin"].astype(int).astype(str))),
        "kind_extent": np.char.add(test["kind"], np.char.add(" ", _band_labels(test["extent_px"],
                                                                               config.extent_bands_px))),
        "kind_sensor": np.char.add(test["kind"], np.char.add(" ", test["sensor"])),
        "object": test["object"],
    }
    rows = []
    for group, labels in groups.items():
        for label in np.unique(labels):
            sel = labels == label
            for method, e in errors.items():
                rows.append({"group": group, "label": label, "method": method, "n": int(sel.sum()),
                             "mean_px": float(e["px"][sel].mean()), "median_px": float(np.median(e["px"][sel])),
                             "p90_px": float(np.percentile(e["px"][sel], 90)),
                             "mean_urad": float(e["urad"][sel].mean()),
                             "median_urad": float(np.median(e["urad"][sel])),
                             "mean_along_px": float(e["along_px"][sel].mean())})
    return rows


SUMMARY_COLUMNS = ["group", "label", "method", "n", "mean_px", "median_px", "p90_px", "mean_urad", "median_urad",
                   "mean_along_px"]


def run_study(dataset: Path, config: StudyConfig, progress: bool = True) -> tuple[Measurements, dict, list[dict]]:
    """Measure, correct and summarise: (test measurements, per-method errors, summary rows)."""
    m = measure_dataset(dataset, config, progress)
    fit, test = m.subset(m["split"] != "test"), m.subset(m["split"] == "test")
    require(len(test) > 0 and len(fit) > 0, f"{dataset}: the study needs both test and train/val images")
    errors = bearing_errors(StoredDataset.open(dataset).camera(), test, estimate_centres(fit, test, config))
    return test, errors, summarise(test, errors, config)
