"""Human-readable lines from an evaluation report (what the scripts print)."""

from __future__ import annotations

from prlearn.learn.model import RESOLVED_LIT_RADIUS_PX


def summary_lines(report: dict) -> list[str]:
    lines = [f"test accuracy {100 * report['accuracy']:.1f} % over {report['test_images']} images "
             f"(ECE {report['expected_calibration_error']:.3f}; {report.get('routing', 'operational')} routing)"]
    if report.get("members"):
        lines.append(f"ensemble: {report['run_dir']} with {', '.join(report['members'])} (mean of calibrated logits)")
    large = next(k for k in report["accuracy_by_bin"][0] if k.startswith("accuracy_extent_ge"))
    lines.append(f"{'bin':>4} {'sensor':>8} {'all':>7} {large.replace('accuracy_', ''):>18}")
    for row in report["accuracy_by_bin"]:
        lines.append(f"{row['bin']:>4} {row['sensor']:>8} {_percent(row['accuracy']):>7} {_percent(row[large]):>18}")
    if "accuracy_by_lit_radius" in report:
        lines.append(lit_radius_line(report["accuracy_by_lit_radius"], large.replace("accuracy_extent_", "")))
    novelty = report["novelty"]
    for score in ("mahalanobis", "energy", "max_softmax", "energy_per_bin", "max_softmax_per_bin"):
        if score not in novelty:  # a report need not hold every score
            continue
        lines.append(f"novelty ({score}): AUROC {novelty[score]['auroc']:.3f} "
                     f"({novelty[score]['auroc_correct_known']:.3f} against correctly recognised known images), "
                     f"{100 * novelty[score]['rejected_at_95_recall']:.1f} % of novel images rejected at 95 % recall")
    if "energy_gate" in novelty:
        gate = novelty["energy_gate"]
        lines.append(f"novelty gate of prlearn.Recognizer (energy, per-bin thresholds at 95 % of known validation "
                     f"images): {100 * gate['novel_flagged']:.1f} % of novel and {100 * gate['known_flagged']:.1f} % "
                     "of known test images called unknown")
    if "tracks" in report:
        lines += track_lines(report["tracks"])
    lines.append(f"report: {report.get('eval_dir', report['run_dir'] + '/eval')}/report.json")  # older reports: RUN/eval
    return lines


def _percent(share: float | None) -> str:
    """``share`` as a percentage with one decimal, or "none" where no image was counted (a share of nothing)."""
    return "none" if share is None else f"{100 * share:.1f}%"


def lit_radius_line(rows: list[dict], large: str, resolved_px: float = RESOLVED_LIT_RADIUS_PX) -> str:
    """Per bin: accuracy of the large images whose lit blob has a radius of gyration >= ``resolved_px`` and of those
    below it (glints, thin crescents), with the share of those below; ranges count by their lower edge, so the
    split is exact when ``resolved_px`` is one of the edges (it is with the default ``eval.lit_radius_edges_px``)."""
    parts = []
    for k in dict.fromkeys(r["bin"] for r in rows):
        groups = [[r for r in rows if r["bin"] == k and (r["radius_lo_px"] >= resolved_px) == side] for side in (1, 0)]
        acc = [sum(r["accuracy"] * r["count"] for r in g) / max(1, sum(r["count"] for r in g)) for g in groups]
        parts.append(f"{k}: {100 * acc[0]:.1f} / {100 * acc[1]:.1f} ({100 * sum(r['share'] for r in groups[1]):.0f} %)")
    return (f"{large} images, lit radius >= / < {resolved_px:g} px (share below), by bin: " + ", ".join(parts))


def track_lines(tracks: dict) -> list[str]:
    """Accuracy per bin after 1 frame and after ``frames_reported``, calibration, decision and novelty of tracks."""
    n, by = tracks["frames_reported"], tracks["accuracy_by_frames"]
    fusion, decision = tracks["fusion"], tracks["decision"]
    bins = " | ".join(f"{100 * v[0]:.1f} -> {100 * v[n - 1]:.1f}" for k, v in by.items() if k != "all")
    lines = [f"tracks: {100 * by['all'][0]:.1f} % correct after 1 frame, {100 * by['all'][n - 1]:.1f} % after {n} "
             f"({tracks['known_tracks']} test tracks; bins {', '.join(k for k in by if k != 'all')}: {bins} %)",
             f"tracks: ECE {tracks['ece']:.3f} after {n} frames ({tracks['ece_plain_sum']:.3f} summed plainly; "
             f"{fusion['model']} correlation {fusion['correlation']:.2f})"]
    if decision["median_frames"] is not None:
        lines.append(f"tracks: {100 * decision['decided_share']:.1f} % decided at posterior "
                     f">= {decision['threshold']:.2f} (median {decision['median_frames']:.0f} frames, 90 % within "
                     f"{decision['p90_frames']:.0f}; {100 * decision['error_rate_of_decisions']:.1f} % of them wrong)")
    if "accuracy_by_lit_radius" in tracks:
        acc = {(r["bin"], r["resolved"]): f"{100 * r[f'accuracy_{n}_frames']:.1f}" for r in tracks["accuracy_by_lit_radius"]}
        parts = [f"{k}: {acc.get((k, True), '-')} / {acc.get((k, False), '-')}" for k in dict.fromkeys(b for b, _ in acc)]
        lines.append(f"tracks: after {n} frames, median lit radius >= / < {RESOLVED_LIT_RADIUS_PX:g} px, by bin: "
                     + ", ".join(parts) + " %")
    lines.append(f"tracks: novelty ({tracks['novelty_score']}) AUROC {tracks['novelty_auroc']:.3f} over {n} frames, "
                 f"{100 * tracks['novel_rejected_at_95_recall']:.1f} % of novel tracks rejected at 95 % recall")
    return lines
