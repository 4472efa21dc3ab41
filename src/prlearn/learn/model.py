"""The five-conv recogniser of Christian et al. (2019), seed 000 section 3.2, Fig. 7.

conv1, conv2, max-pool, conv3, conv4, max-pool, conv5, then three fully connected hidden
layers and the class logits. Widths, kernels, normalisation and dropout come from
:class:`ModelConfig` (the Hydra ``model`` group). The network takes the stored 16-bit
image divided by 65535 ([N, 1, H, W] float32, image rows first) and normalises it itself
(:class:`InputNormalization`), so an exported graph accepts raw images.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from statistics import NormalDist

import torch
from torch import nn

from prlearn.errors import require
from prlearn.schema import build


@dataclass(frozen=True)
class ModelConfig:
    """Architecture of one bin network; ``asdict`` of it is stored in checkpoints and ONNX metadata.

    These defaults are the ``model=five_conv`` config group's (``prlearn.config.learning`` registers them), so
    ``FiveConvNet()`` from Python is the network the configs train.
    """

    input_size: int = 16           # side of the scale-normalised crop the convolutions see
    channels: tuple[int, ...] = (32, 32, 64, 64, 128)
    kernels: tuple[int, ...] = (5, 3, 3, 3, 3)
    fc: tuple[int, ...] = (256, 128, 64)
    num_classes: int = 14
    norm: str = "batch"          # batch | none
    dropout: float = 0.0         # before each fully connected hidden layer
    head_pool: int = 4           # conv5 features are average-pooled to head_pool x head_pool
    background_quantile: float = 0.25
    gamma: float = 0.5           # brightness compression after peak normalisation
    crop_scale: float = 2.5      # crop half-width in radii of gyration of the blob
    crop_supersample: int = 3    # anti-aliasing: samples per crop pixel along each axis
    orient: bool = True          # rotate the crop to the blob's major axis (roll invariance)
    mirror: bool = True          # with orient: also reflect it so the skew across that axis is positive
    noise_floor: float = 0.0     # > 0: subtract the background's mean + this many noise sigmas (0: the quantile alone)

    def __post_init__(self) -> None:
        require(len(self.channels) == 5 and len(self.kernels) == 5,
                f"model.channels and model.kernels: need 5 values each (five conv layers), got "
                f"{len(self.channels)} and {len(self.kernels)}")
        require(len(self.fc) == 3, f"model.fc: need 3 hidden widths, got {len(self.fc)}")
        require(all(k % 2 == 1 and k > 0 for k in self.kernels), f"model.kernels: must be odd, got {self.kernels}")
        require(self.norm in ("batch", "none"), f"model.norm: must be batch or none, got {self.norm!r}")
        require(self.input_size % (4 * self.head_pool) == 0,
                f"model.input_size: must be a multiple of 4 * head_pool = {4 * self.head_pool}, got {self.input_size}")
        require(0.0 <= self.dropout < 1.0, f"model.dropout: must be in [0, 1), got {self.dropout}")
        require(0.0 <= self.background_quantile < 0.5, "model.background_quantile: must be in [0, 0.5)")
        require(self.gamma > 0, "model.gamma: must be > 0")
        require(self.crop_scale > 0, "model.crop_scale: must be > 0")
        require(self.crop_supersample >= 1, "model.crop_supersample: must be >= 1")
        require(0.0 <= self.noise_floor <= 10.0, f"model.noise_floor: must be in [0, 10] sigmas, got {self.noise_floor}")
        require(self.orient or not self.mirror, "model.mirror: needs model.orient=true (it reflects the oriented crop)")

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict) -> ModelConfig:
        """From the ``model`` config group or a checkpoint's stored dict (one-line error on a bad key)."""
        return build(cls, values, "model")


#: The least peak above the background (in units of full scale: 16 DN of a 16-bit image) of an image with an
#: object in it; a stored image of a lit object peaks at 15-95 % of full scale (``prlearn.render.sensor``).
MIN_CONTRAST = 16 / 65535

#: With ``noise_floor``, the least peak above the sky's mean, in sky noise sigmas, of an image with an object in it:
#: the brightest of a frame's sky pixels lies 3-5 sigma above the mean at 32-256 px (measured) and about 5 sigma at
#: 1024 x 1024 (Gaussian tail), so a frame of sky alone is rejected, while a stored image of a lit object, its peak at
#: 15-95 % of full scale, lies tens to hundreds of sigmas above it (docs/robustness.md).
DETECTION_SIGMA = 6.0


#: The lit blob's radius of gyration (px) from which an image shows shape (:meth:`InputNormalization.lit_radius_px`):
#: below it the blob is a glint or a sliver, magnified by the crop into little more than the PSF
#: (docs/recognition_results.md, "What limits bins 3 and 4", measures what that costs).
RESOLVED_LIT_RADIUS_PX = 3.0


#: The quantile that, with the background quantile below it, measures the background's noise (``noise_floor``): the
#: frame's lower 45 % is sky while the object covers under 55 % of it, and an upper quantile stays clear of the values
#: that a sensor's zero clips when its read noise is comparable to its bias.
NOISE_QUANTILE = 0.45


class InputNormalization(nn.Module):
    """Raw image in [0, 1] to a background-free, peak-normalised, scale-normalised crop.

    1. b = the per-image ``quantile`` of the pixel values (sensor bias and sky: the object
       covers well under 75 % of the frame); y = clamp(x - b, 0) / max(x - b). With
       ``noise_floor`` = k > 0, the background's noise is removed as well: its standard
       deviation from two of its quantiles, sigma = (q_0.45 - b) / (z(quantile) - z(0.45)) for
       Gaussian read noise (z(q) = -Phi^-1(q), the standard normal's), and y = clamp(x - f, 0) /
       max(x - f) with the floor f = b + (z(quantile) + k) sigma, the background's mean plus
       k sigma. The crop's ``gamma`` < 1 lifts faint pixels, so without this the noise floor
       becomes a texture whose strength follows the camera's read noise and exposure
       (sqrt(sigma / peak)), and a network that learned one camera reads another's as
       another object (docs/recognition.md, "Input normalisation").
    2. Blob moments over the pixels with y > ``threshold``: centroid (u_c, v_c) and radius
       of gyration r_g = sqrt(sum y |p - p_c|^2 / sum y) (pixels).
    3. With ``orient``, the crop's x axis along the blob's major axis (second-moment
       tensor), signed so that the third moment along it is positive: the image is then
       independent of the roll about the boresight, up to near-symmetric blobs. With
       ``mirror``, the crop's y axis is also signed so that the third moment along it is
       positive: the crop is then the same for an image and its mirror image.
    4. A ``size`` x ``size`` crop centred on the centroid, half-width ``crop_scale`` * r_g
       (at least ``min_half_px``): bilinear samples on a grid ``supersample`` times finer,
       averaged in ``supersample`` x ``supersample`` blocks (anti-aliased when a large
       object is shrunk), then y ** ``gamma``.

    Range (hence apparent extent), exposure, bias and albedo change the image but not the
    identity; this removes them inside the graph, so an exported model takes raw images
    and the network sees each object at one scale whatever its extent in pixels.

    :meth:`crop_and_validity` also says which images can be recognised at all: every pixel
    finite and in [0, 1] (the input convention), and a peak at least :data:`MIN_CONTRAST`
    above the background (a blank or constant frame has no object to recognise); with
    ``noise_floor``, also at least :data:`DETECTION_SIGMA` sky sigmas above the sky's mean (a
    frame of sky noise alone has none either).
    """

    def __init__(self, size: int, quantile: float, gamma: float, crop_scale: float, supersample: int = 1,
                 orient: bool = False, mirror: bool = False, threshold: float = 0.05, min_half_px: float = 2.0,
                 eps: float = 1e-6, noise_floor: float = 0.0):
        super().__init__()
        self.orient, self.mirror, self.noise_floor = orient, mirror, noise_floor
        require(noise_floor == 0 or quantile < NOISE_QUANTILE,
                f"model.background_quantile: must be below {NOISE_QUANTILE} with model.noise_floor > 0, got {quantile}")
        self.z_background = -NormalDist().inv_cdf(quantile) if noise_floor > 0 else 0.0
        self.z_upper = -NormalDist().inv_cdf(NOISE_QUANTILE)
        self.size, self.quantile, self.gamma, self.crop_scale = size, quantile, gamma, crop_scale
        self.supersample, self.threshold, self.min_half_px, self.eps = supersample, threshold, min_half_px, eps
        fine = size * supersample
        steps = (2 * torch.arange(fine, dtype=torch.float32) + 1) / fine - 1  # sample centres in [-1, 1]
        self.register_buffer("steps", steps, persistent=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.crop_and_validity(x)[0]

    def crop_and_validity(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The crops [N, 1, size, size] of images [N, 1, H, W] and whether each image is valid [N] (class docstring);
        an invalid image's crop is made from its finite pixels and means nothing."""
        n, _, h, w = x.shape
        y, valid, (uc, vc, rg, cos, sin, hand) = self.blob(x)
        half = torch.clamp(self.crop_scale * rg, min=self.min_half_px)
        fine = self.size * self.supersample
        sx = self.steps.reshape(1, 1, fine)  # along crop columns
        sy = self.steps.reshape(1, fine, 1)  # along crop rows
        cos, sin, half = cos.reshape(n, 1, 1), sin.reshape(n, 1, 1), half.reshape(n, 1, 1)
        sy = hand.reshape(n, 1, 1) * sy
        # Pixel (u, v) = centre + half * R(theta) (sx, hand sy); grid_sample, align_corners=False: p -> (2 p + 1) / W - 1.
        gx = (2 * uc.reshape(n, 1, 1) + 1) / w - 1 + (2 * half / w) * (cos * sx - sin * sy)
        gy = (2 * vc.reshape(n, 1, 1) + 1) / h - 1 + (2 * half / h) * (sin * sx + cos * sy)
        grid = torch.stack([gx, gy], dim=-1)
        crop = nn.functional.grid_sample(y.reshape(n, 1, h, w), grid, mode="bilinear", padding_mode="zeros",
                                         align_corners=False)
        if self.supersample > 1:
            crop = nn.functional.avg_pool2d(crop, self.supersample)
        return torch.pow(crop.clamp(min=0.0) + self.eps, self.gamma), valid

    def blob(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, tuple[torch.Tensor, ...]]:
        """Steps 1-2 of the class docstring for images [N, 1, H, W]: y [N, H * W], whether each image is valid [N],
        and the blob's moments (:meth:`moments`: centroid, r_g, major axis, handedness, each [N, 1])."""
        n, _, h, w = x.shape
        flat = x.reshape(n, h * w)
        finite = torch.isfinite(flat)
        in_range = (finite & (flat >= 0.0) & (flat <= 1.0)).all(dim=1)
        flat = torch.where(finite, flat, torch.zeros_like(flat))  # keeps the arithmetic below finite
        background, sigma = self.sky(flat)
        y = torch.clamp(flat - background, min=0.0)
        peak = y.amax(dim=1, keepdim=True)
        valid = in_range & (peak[:, 0] >= MIN_CONTRAST)
        if sigma is not None:
            valid = valid & (peak[:, 0] >= (self.z_background + DETECTION_SIGMA) * sigma[:, 0])
            y = torch.clamp(y - (self.z_background + self.noise_floor) * sigma, min=0.0)
            peak = y.amax(dim=1, keepdim=True)
        y = y / (peak + self.eps)
        weight = y * (y > self.threshold).to(y.dtype)
        return y, valid, self.moments(weight, h, w)

    def lit_radius_px(self, x: torch.Tensor) -> torch.Tensor:
        """The blob's radius of gyration r_g [N] (pixels; step 2 of the class docstring) of images [N, 1, H, W].

        It measures how much of the object is lit and resolved, from the image alone: at high
        phase an object 16 px across may show only a glint (r_g about 1 px), whose crop is
        the point-spread function magnified, with little shape left in it.
        """
        return self.blob(x)[2][2].reshape(-1)

    def background(self, flat: torch.Tensor, pixels: int | None = None) -> torch.Tensor:
        """The lower ``quantile`` [N, 1] of each row of pixels [N, P]: the (k+1)-th smallest, k = floor(q (P - 1)).

        ``pixels``: the frame's pixel count P when ``flat`` holds only its lowest values (at least k + 1 of them).
        The maximum of an unsorted top-k is exact and 5x faster than a sort (it exports as ONNX TopK).
        """
        k = int(self.quantile * ((pixels or flat.shape[1]) - 1))
        return torch.topk(flat, k + 1, dim=1, largest=False, sorted=False).values.amax(dim=1, keepdim=True)

    def sky(self, flat: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """The background quantile b [N, 1] of rows of pixels [N, P] and, with ``noise_floor``, the sky's noise
        standard deviation [N, 1] (step 1 of the class docstring; None without): exact for Gaussian noise on a
        frame the object covers under 55 % of, with under ``quantile`` of its pixels clipped at zero.

        b is taken from the lowest 45 % of the pixels, which the upper quantile's top-k already holds.
        """
        if self.noise_floor == 0:
            return self.background(flat), None
        k = int(NOISE_QUANTILE * (flat.shape[1] - 1))
        lowest = torch.topk(flat, k + 1, dim=1, largest=False, sorted=False).values
        background = self.background(lowest, flat.shape[1])
        return background, (lowest.amax(dim=1, keepdim=True) - background) / (self.z_background - self.z_upper)

    def moments(self, weight: torch.Tensor, h: int, w: int) -> tuple[torch.Tensor, ...]:
        """Centroid (u_c, v_c), radius of gyration r_g, major axis (cos, sin) and handedness [N, 1] of weights [N, h * w].

        From :func:`central_moments` (float64: the major axis of a near-round blob is
        ill-conditioned, and float32 sums in another order, as onnxruntime runs them, would
        turn its crop). The axis angle comes from the half-angle identities (no atan2,
        ONNX-friendly) and is signed so that the third moment along it is positive. The
        handedness is +1, or with ``mirror`` the sign of the third moment along the minor
        axis (-sin, cos).
        """
        mass, uc, vc, mu = central_moments(weight, h, w, self.eps)
        mu20, mu02, mu11 = (mu[:, i:i + 1] for i in range(3))
        rg = torch.sqrt(torch.clamp((mu20 + mu02) / mass, min=0.0))
        hand = torch.ones_like(rg)
        if not self.orient:
            cos, sin = torch.ones_like(rg), torch.zeros_like(rg)
        else:
            r = torch.sqrt((mu20 - mu02) ** 2 + 4 * mu11**2) + self.eps
            cos2, sin2 = (mu20 - mu02) / r, 2 * mu11 / r
            cos = torch.sqrt(torch.clamp((1 + cos2) / 2, min=0.0))
            sin = _sign(sin2) * torch.sqrt(torch.clamp((1 - cos2) / 2, min=0.0))  # not sign(): 0 at 90 deg
            norm = torch.sqrt(cos**2 + sin**2) + self.eps
            cos, sin = cos / norm, sin / norm
            flip = _sign(third_moment_along(mu, cos, sin))
            cos, sin = cos * flip, sin * flip
            if self.mirror:
                hand = _sign(third_moment_along(mu, -sin, cos))
        return tuple(t.to(weight.dtype) for t in (uc, vc, rg, cos, sin, hand))


def third_moment_along(mu: torch.Tensor, cos: torch.Tensor, sin: torch.Tensor) -> torch.Tensor:
    """sum w ((u - u_c) cos + (v - v_c) sin)^3 [N, 1] from the central moments mu [N, 7] of :func:`central_moments`."""
    mu30, mu21, mu12, mu03 = (mu[:, i:i + 1] for i in range(3, 7))
    return cos**3 * mu30 + 3 * cos**2 * sin * mu21 + 3 * cos * sin**2 * mu12 + sin**3 * mu03


def _sign(x: torch.Tensor) -> torch.Tensor:
    """-1 where x < 0, else +1 (unlike ``torch.sign``, never 0)."""
    return torch.where(x < 0, -torch.ones_like(x), torch.ones_like(x))


def central_moments(weight: torch.Tensor, h: int, w: int, eps: float = 1e-6) -> tuple[torch.Tensor, ...]:
    """Mass, centroid and central moments of pixel weights [N, h * w] (row-major, u = column, v = row), float64.

    One product of the weights with the monomials 1, u, v, u^2, v^2, uv, u^3, u^2 v, u v^2,
    v^3 gives the raw moments M_pq = sum w u^p v^q; the binomial expansion about the
    centroid u_c = M_10 / (M_00 + eps), v_c likewise, gives the central moments
    mu_pq = sum w (u - u_c)^p (v - v_c)^q, e.g. mu_30 = M_30 - 3 u_c M_20 + 3 u_c^2 M_10 - u_c^3 M_00
    (exact for any u_c). Returns mass M_00 + eps, u_c, v_c [N, 1] and mu [N, 7] in the order
    mu_20, mu_02, mu_11, mu_30, mu_21, mu_12, mu_03.
    """
    v, u = torch.meshgrid(torch.arange(h, dtype=torch.float64, device=weight.device),
                          torch.arange(w, dtype=torch.float64, device=weight.device), indexing="ij")
    u, v = u.reshape(-1), v.reshape(-1)
    basis = torch.stack([torch.ones_like(u), u, v, u * u, v * v, u * v, u**3, u * u * v, u * v * v, v**3], dim=1)
    m = weight.to(torch.float64) @ basis  # [N, 10]
    m00, m10, m01, m20, m02, m11, m30, m21, m12, m03 = (m[:, i:i + 1] for i in range(10))
    mass = m00 + eps
    uc, vc = m10 / mass, m01 / mass
    mu = [m20 - 2 * uc * m10 + uc**2 * m00,
          m02 - 2 * vc * m01 + vc**2 * m00,
          m11 - uc * m01 - vc * m10 + uc * vc * m00,
          m30 - 3 * uc * m20 + 3 * uc**2 * m10 - uc**3 * m00,
          m21 - vc * m20 - 2 * uc * m11 + 2 * uc * vc * m10 + uc**2 * m01 - uc**2 * vc * m00,
          m12 - uc * m02 - 2 * vc * m11 + 2 * uc * vc * m01 + vc**2 * m10 - uc * vc**2 * m00,
          m03 - 3 * vc * m02 + 3 * vc**2 * m01 - vc**3 * m00]
    return mass, uc, vc, torch.cat(mu, dim=1)


def _conv_block(c_in: int, c_out: int, kernel: int, norm: str) -> list[nn.Module]:
    layers: list[nn.Module] = [nn.Conv2d(c_in, c_out, kernel, padding=kernel // 2, bias=norm == "none")]
    if norm == "batch":
        layers.append(nn.BatchNorm2d(c_out))
    return layers + [nn.ReLU(inplace=True)]


class CropClassifier(nn.Module):
    """A bin network: its ``normalize`` (:class:`InputNormalization`) makes the crop, its ``classify`` the logits."""

    normalize: InputNormalization

    def classify(self, crop: torch.Tensor) -> torch.Tensor:
        """Logits [N, num_classes] of crops [N, 1, S, S]: what each kind of bin network defines."""
        raise NotImplementedError(f"{type(self).__name__} does not define classify")

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        """Logits [N, num_classes] of images [N, 1, H, W] (16-bit values / 65535), divided by ``temperature``;
        NaN for an image that cannot be recognised (non-finite or out-of-range pixels, no object above the
        background: ``InputNormalization.crop_and_validity``), never a confident class."""
        crop, valid = self.normalize.crop_and_validity(image)
        logits = self.classify(crop)
        return torch.where(valid.reshape(-1, 1), logits, torch.full_like(logits, float("nan")))


class FiveConvNet(CropClassifier):
    """Seed Fig. 7: five convolutions with two max-pools, three hidden FC layers, class logits."""

    def __init__(self, config: ModelConfig = ModelConfig()):
        super().__init__()
        self.config = config
        c, k = (1, *config.channels), config.kernels
        layers: list[nn.Module] = []
        for i in range(5):
            layers += _conv_block(c[i], c[i + 1], k[i], config.norm)
            if i in (1, 3):
                layers.append(nn.MaxPool2d(2))
        self.normalize = InputNormalization(config.input_size, config.background_quantile, config.gamma,
                                            config.crop_scale, config.crop_supersample, config.orient,
                                            config.mirror, noise_floor=config.noise_floor)
        pool = config.input_size // 4 // config.head_pool  # a fixed kernel exports to ONNX with dynamic shapes
        self.features = nn.Sequential(*layers, nn.AvgPool2d(pool) if pool > 1 else nn.Identity(), nn.Flatten())
        widths = (c[-1] * config.head_pool**2, *config.fc)
        head: list[nn.Module] = []
        for w_in, w_out in zip(widths[:-1], widths[1:]):
            head += [nn.Dropout(config.dropout), nn.Linear(w_in, w_out), nn.ReLU(inplace=True)]
        self.head = nn.Sequential(*head, nn.Linear(widths[-1], config.num_classes))
        # Temperature scaling (prlearn.learn.calibration): 1 while training; set from a run's calibration.json.
        self.register_buffer("temperature", torch.ones(()), persistent=False)

    def classify(self, crop: torch.Tensor) -> torch.Tensor:
        """Logits [N, num_classes] of crops [N, 1, S, S] made by ``normalize``, divided by ``temperature``."""
        return self.head[-1](self.embed_crop(crop)) / self.temperature

    def embed(self, image: torch.Tensor) -> torch.Tensor:
        """The last hidden layer's activations [N, fc[-1]] (the features novelty detection works on)."""
        return self.embed_crop(self.normalize(image))

    def embed_crop(self, crop: torch.Tensor) -> torch.Tensor:
        """The last hidden layer's activations [N, fc[-1]] of crops [N, 1, S, S] made by ``normalize`` (the
        convolutions run channels-last, the layout the network is trained and loaded in)."""
        return self.head[:-1](self.features(crop.contiguous(memory_format=torch.channels_last)))


def training_flops_per_image(config: ModelConfig) -> float:
    """Multiply-add FLOPs (2 per MAC) of one forward + backward pass, counted as 3x the forward convs and FCs."""
    size, c_in, total = config.input_size, 1, 0.0
    for i, (c_out, k) in enumerate(zip(config.channels, config.kernels)):
        total += 2.0 * size * size * c_out * c_in * k * k
        c_in = c_out
        if i in (1, 3):
            size //= 2
    widths = (c_in * config.head_pool**2, *config.fc, config.num_classes)
    total += sum(2.0 * a * b for a, b in zip(widths[:-1], widths[1:]))
    return 3.0 * total
