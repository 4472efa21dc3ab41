"""Render a dataset: ``python scripts/render.py dataset.name=NAME dataset.images_per_object_per_bin=N``.

Writes ``<paths.renders>/<dataset.name>/`` (images, manifest.csv, config.yaml, contact
sheet). Interrupted jobs resume where they stopped; ``shard=k num_shards=n`` renders one
part (e.g. ``-m shard=0,1,2,3 num_shards=4`` with a joblib or submitit launcher).
"""

import hydra
from omegaconf import DictConfig

from prlearn.cli import plain, user_errors_exit
from prlearn.tasks.render import run_render


@hydra.main(version_base="1.3", config_path="../conf", config_name="render")
@user_errors_exit
def main(cfg: DictConfig) -> None:
    report, sheet = run_render(plain(cfg))
    print(f"rendered {report.rendered} images ({report.skipped} already done) with {report.variant} into {report.path}"
          f"; {report.redrawn} views drawn again (no lit surface)")
    if sheet is not None:
        print(f"manifest: {report.path / 'manifest.csv'}\ncontact sheet: {sheet}")
    else:
        print("manifest not written yet: other shards are still missing")


if __name__ == "__main__":
    main()
