"""Human-readable lines from an evaluation report (what the scripts print)."""

from __future__ import annotations


def summary_lines(report: dict) -> list[str]:
    lines = [f"test accuracy {100 * report['accuracy']:.1f} % over {report['test_images']} images "
             f"(ECE {report['expected_calibration_error']:.3f}; {report.get('routing', 'operational')} routing)"]
    large = next(k for k in report["accuracy_by_bin"][0] if k.startswith("accuracy_extent_ge"))
    lines.append(f"{'bin':>4} {'sensor':>8} {'all':>7} {large.replace('accuracy_', ''):>18}")
    for row in report["accuracy_by_bin"]:
        lines.append(f"{row['bin']:>4} {row['sensor']:>8} {100 * row['accuracy']:6.1f}% {100 * row[large]:17.1f}%")
    novelty = report["novelty"]
    for score in ("mahalanobis", "energy", "max_softmax", "energy_per_bin", "max_softmax_per_bin"):
        if score not in novelty:  # a report need not hold every score
            continue
        lines.append(f"novelty ({score}): AUROC {novelty[score]['auroc']:.3f} "
                     f"({novelty[score]['auroc_correct_known']:.3f} against correctly recognised known images), "
                     f"{100 * novelty[score]['rejected_at_95_recall']:.1f} % of novel images rejected at 95 % recall")
    lines.append(f"report: {report['run_dir']}/eval/report.json")
    return lines
