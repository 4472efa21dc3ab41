# prlearn.learn.model.ModelConfig: seed 000 Fig. 7 (conv1, conv2, pool, conv3, conv4, pool, conv5, 3 FC, logits).
input_size: 16                # side of the scale-normalised crop the convolutions see (any camera size); 16 trains
                              # as well per epoch as 32 at 2.8 x the speed (docs/recognition.md)
channels: [32, 32, 64, 64, 128]
kernels: [5, 3, 3, 3, 3]
fc: [256, 128, 64]
num_classes: 14
norm: batch                   # batch | none
dropout: 0.0                  # before each FC layer; 0.1 cost 0.6-0.9 points in the quick budget (docs/recognition.md)
head_pool: 4                  # conv5 features average-pooled to 4 x 4 before the FC layers (a 16 x 16 crop
                              # already gives 4 x 4 there: the pool is then the identity)
background_quantile: 0.25     # input normalisation inside the graph: subtract this pixel quantile ...
gamma: 0.5                    # ... divide by the peak, raise to gamma
crop_scale: 2.5               # crop half-width in radii of gyration of the blob
crop_supersample: 3           # anti-aliasing of the crop: 3 x 3 samples per crop pixel
orient: true                  # rotate the crop to the blob's major axis: independent of roll about the boresight
mirror: true                  # and reflect it so its skew across that axis is positive: an image and its mirror
                              # image give one crop (+2.1 points on bin 4 against none, +0.5 against mirror flips)
