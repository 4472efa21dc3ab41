"""Pose errors per frame and the seed's summary figures (seed 001, section 3 and Table 2).

Errors (camera frame): position error per axis t_est - t_true (m), angular error = angle
of R_est R_true^T (the quaternion difference, deg), range error |t_est| - |t_true| (m). A
frame is *within 1 %* when |range error| <= 0.01 |t_true| (the recommended accuracy the
seed cites); lost frames are never within. The cross-correlation of angular-error peaks
with position errors is the Pearson correlation of the angular error with the position
error norm over tracked frames (and its maximum over lags up to ``max_lag`` frames).
"""

from __future__ import annotations

import numpy as np


def rotation_angle_deg(r_a: np.ndarray, r_b: np.ndarray) -> float:
    """Angle (deg) of the rotation r_a r_b^T."""
    c = (np.trace(r_a @ r_b.T) - 1) / 2
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def frame_errors(r_est, t_est, r_true, t_true) -> dict:
    if r_est is None:
        nan = float("nan")
        return {"err_x": nan, "err_y": nan, "err_z": nan, "angle_deg": nan, "range_err": nan, "within_1pct": False}
    d = np.asarray(t_est) - np.asarray(t_true)
    range_err = float(np.linalg.norm(t_est) - np.linalg.norm(t_true))
    return {"err_x": float(d[0]), "err_y": float(d[1]), "err_z": float(d[2]),
            "angle_deg": rotation_angle_deg(r_est, r_true), "range_err": range_err,
            "within_1pct": bool(abs(range_err) <= 0.01 * np.linalg.norm(t_true))}


def peak_correlation(angle: np.ndarray, position: np.ndarray, max_lag: int = 5) -> tuple[float, float]:
    """(correlation at lag 0, max |correlation| over lags -max_lag..max_lag) of two series, NaN frames dropped."""
    ok = np.isfinite(angle) & np.isfinite(position)
    a, p = angle[ok], position[ok]
    if len(a) < 3 or np.std(a) == 0 or np.std(p) == 0:
        return float("nan"), float("nan")
    a, p = (a - a.mean()) / a.std(), (p - p.mean()) / p.std()
    lags = [float(np.mean(a[max(0, -k):len(a) - max(0, k)] * p[max(0, k):len(p) - max(0, -k)]))
            for k in range(-max_lag, max_lag + 1) if len(a) - abs(k) >= 3]
    return float(np.mean(a * p)), float(max(lags, key=abs))


def summarise(rows: list[dict]) -> dict:
    """frames, lost, reacquired, truth_resets (uses of the truth after frame 0), within_1pct (%), median angle and
    position error (m, and % of the range), mean step times, correlation; medians over tracked frames."""
    angle = np.array([r["angle_deg"] for r in rows])
    position = np.linalg.norm(np.array([[r["err_x"], r["err_y"], r["err_z"]] for r in rows]), axis=1)
    lag0, best = peak_correlation(angle, position)
    tracked = np.isfinite(angle)
    relative = 100.0 * position / np.array([r["range_m"] for r in rows], dtype=float)
    return {"frames": len(rows), "lost": int(sum(r["lost"] for r in rows)),
            "reacquired": int(sum(r["reacquired"] for r in rows)),
            "truth_resets": int(sum(r["truth_reset"] for r in rows)),
            "within_1pct": 100.0 * float(np.mean([r["within_1pct"] for r in rows])),
            "median_angle_deg": float(np.median(angle[tracked])) if tracked.any() else float("nan"),
            "median_position_m": float(np.median(position[tracked])) if tracked.any() else float("nan"),
            "median_position_pct": float(np.median(relative[tracked])) if tracked.any() else float("nan"),
            "features_ms": 1e3 * float(np.mean([r["features_s"] for r in rows])),
            "matching_ms": 1e3 * float(np.mean([r["matching_s"] for r in rows])),
            "pnp_ms": 1e3 * float(np.mean([r["pnp_s"] for r in rows])),
            "appearance_ms": 1e3 * float(np.mean([r["appearance_s"] for r in rows])),
            "reacquire_ms": 1e3 * float(np.mean([r["reacquire_s"] for r in rows])),
            "angle_position_correlation": lag0, "angle_position_correlation_max_lag": best}
