"""Recognition beyond the catalog: ``python scripts/transfer.py run_dir=RUN catalog.path=FILE [objects=[...]]
['tracks={}']``.

Renders the catalog file's meshes of the run's objects like the run's dataset (test only) and
writes ``accuracy_by_bin.csv``, ``accuracy_by_object.csv``, ``by_object_and_bin.csv`` and
``taken_for.csv`` (the classes each object's images are predicted as) and ``report.json`` (with the
share of images flagged novel) into the run folder; beside each object's accuracy, the run's accuracy
on its own test images of that object (when it has been evaluated). With ``'tracks={}'`` (or changes to the
run's tracks keys, e.g. ``'tracks={frame_interval_s: 6.0, name: tracks_6s}'``) also tracks of those meshes, fused
as the run's evaluation fitted (``fusion=FILE``: another evaluation's fit, as for another cadence):
``tracks_accuracy_by_frames.csv``, ``tracks_accuracy_by_object.csv``, ``tracks_accuracy.png``, ``track_logits.npz``.
``'members=[RUN2]' eval_dir=DIR`` scores the deep ensemble of RUN and RUN2 instead (DIR: its ``evaluate.py`` out=).
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.transfer import run_transfer


@hydra.main(version_base="1.3", config_path="../conf", config_name="transfer")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    report = run_transfer(plain(cfg), out)
    print(f"{report['images']} images of {report['catalog']}: accuracy {report['accuracy']:.3f}, "
          f"flagged novel {report['flagged_novel']:.3f}")
    for row in report["accuracy_by_bin"]:
        print(f"  bin {row['bin']} {row['sensor']}: {row['accuracy']:.3f}")
    for row in report["accuracy_by_object"]:
        own = "" if row["own_test_accuracy"] is None else f" (the run's own test images: {row['own_test_accuracy']:.3f})"
        print(f"  {row['object']} {row['sensor']}: {row['accuracy']:.3f}{own}")
    for name in dict.fromkeys(row["object"] for row in report["taken_for"]):
        taken = ", ".join(f"{r['taken_for']} {r['share']:.0%}" for r in report["taken_for"] if r["object"] == name)
        print(f"  {name} taken for: {taken}")
    if "tracks" in report:
        tracks = report["tracks"]
        n = tracks["frames_reported"]
        print(f"{tracks['tracks']} tracks: accuracy after 1 / {n} frames "
              f"{tracks['accuracy_by_frames']['all'][0]:.3f} / {tracks['accuracy_by_frames']['all'][n - 1]:.3f}")
        for row in tracks["accuracy_by_object"]:
            print(f"  {row['object']}: {row['accuracy_single_frame']:.3f} / {row[f'accuracy_{n}_frames']:.3f}")
    print(f"results in {out}")


if __name__ == "__main__":
    main()
