"""What ``scripts/graph_recognition.py`` writes: keypoint-graph recognition results, their summary and the graph catalog."""

from __future__ import annotations

from pathlib import Path

from prlearn.catalog import load_catalog
from prlearn.files import write_csv, write_json
from prlearn.keypoints.graphs import save_graphs
from prlearn.schema import build, defaults_of
from prlearn.shape.recognition import RESULT_COLUMNS, RecognitionConfig, run_recognition, summary
from prlearn.tasks import register_defaults


def run_graph_recognition(cfg: dict, out: Path) -> dict:
    """Recognise the catalog's objects by keypoint graphs in every case of ``cfg['recognition']``."""
    config = build(RecognitionConfig, cfg["graph_recognition"], "graph_recognition")
    rows, graphs = run_recognition(config, cfg["progress"], load_catalog(cfg["catalog"]["path"]))
    save_graphs(out / "graphs.npz", graphs)  # the catalog of keypoint graphs, reusable with load_graphs
    table = summary(rows, config)
    write_csv(out / "results.csv", rows, RESULT_COLUMNS)
    write_csv(out / "summary.csv", table, list(table[0]))
    report = {"summary": table}
    write_json(out / "report.json", report)
    return report


register_defaults("graph_recognition", {"graph_recognition": defaults_of(RecognitionConfig())})
