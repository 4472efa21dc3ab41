# The held-out objects for novelty detection (prlearn.catalog.novel): never used in training.
path: novel
