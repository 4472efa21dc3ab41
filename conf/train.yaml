# python scripts/train.py [experiment=quick|smoke|paper] [bin=all|0..4] [optim=default|sgd_paper] [trainer=cpu|gpu|ddp]
# Resume an interrupted run: python scripts/train.py experiment=X hydra.run.dir=RUN
defaults:
  - paths: default
  - hydra: default
  - camera: default
  - bins: seed
  - sensor: default
  - catalog: builtin
  - dataset: default
  - render: default
  - model: five_conv
  - optim: default
  - stream: default
  - tracks: default
  - trainer: cpu
  - callbacks: default
  - logger: csv
  - _self_
  - experiment: quick

task_name: train/${experiment_name}
bin: all
seed: 0
progress: true
overwrite: false             # true: delete the run folder's checkpoints, logs and reports first (a resumed run with
                             # another config is refused otherwise)
warm_start: true             # bin k starts from bin k-1's best weights (bins train in order); false: from scratch
warm_epochs: null            # epochs of a bin that starts from trained weights (null: trainer.max_epochs, like bin 0)
init_from: null              # a trained run folder: bin k starts from its bin k network (fine-tuning, e.g. on a catalog
                             # with your own model of one of its objects); same model config and objects
routing: blend               # at inference: blend = average the networks trained on an image's phase (both, in
                             # the 4 deg overlaps); operational = the one network whose operational range holds it

data:
  source: stored             # stored: the dataset's train split; stream: views rendered while training (the stream
                             # group; no training PNG is written, the dataset gives validation and test images)
  sensors: [crisp, blurry]   # both sensor settings train one network per bin (validate it, with source=stream)
  batch_size: 64             # the recipe's (docs/recognition.md, Recipes); experiment=quick trains at 256
  in_memory: auto            # auto: hold a bin's uint16 images in RAM when they fit in half the free RAM, else read
                             # lazily; either way a recipe without augmentation trains on float32 crops in RAM (1 KiB each)
  num_workers: 0             # > 0 when images are read lazily from disk (the default recipe trains on crops in RAM)
  outliers:                  # outlier exposure (when optim.outlier_weight > 0): random objects of catalog.path=outliers,
    images_per_object_per_bin: 20   # rendered like the dataset into <dataset.name>_outliers, all train split
    seed: 3003

eval:                        # scripts/evaluate.py
  batch_size: 512
  extent_sweep:              # a test-only dataset for accuracy versus apparent size
    extent_px: [2, 48]
    images_per_object_per_bin: 40
    seed: 1001
  novelty:                   # held-out objects (catalog.path: novel) for novelty detection
    images_per_object_per_bin: 40
    seed: 2002
  extent_bin_px: 2
  lit_radius_edges_px: [0, 1, 2, 3, 5, 8]   # accuracy_by_lit_radius: ranges of the lit blob's radius of gyration
  mahalanobis_fit_images: 4000  # per bin: training images the Mahalanobis Gaussians are fit to (null: all)
  sensor_sweep:              # accuracy versus the sensor (prlearn.learn.robustness), a test-only dataset
    name: sensors            # rendered into <dataset.name>_<name>
    images_per_object_per_bin: 20
    seed: 4004
    nominal: crisp           # the sensor setting each parameter is varied around, alone
    psf_sigma_px: [0.3, 0.5, 1.0, 1.5, 2.0, 2.5]
    read_noise_e: [5, 15, 30, 45, 60]
    peak_fraction: [0.15, 0.3, 0.5, 0.7, 0.95]
    combined:                # off-nominal together, inside the stream's training ranges
      - {read_noise_e: 40, peak_fraction: 0.3, psf_sigma_px: 1.0}
      - {read_noise_e: 40, peak_fraction: 0.3, psf_sigma_px: 2.0}

hydra:
  sweep:
    subdir: .                # every bin of a multirun writes into the one run folder
