name: default
objects: []                      # empty: every catalog object
images_per_object_per_bin: 40
splits: {train: 0.7, val: 0.15, test: 0.15}
extent_px: [8, 48]               # apparent bounding-sphere diameter, pixels (down to 1-2 px for unresolved studies)
max_offset_px: 4.0               # random offset of the object from the image centre, per axis
seed: 0
