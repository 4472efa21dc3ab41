r"""Scale space of a vertex signal on a mesh by implicit heat diffusion (seed 000, section 2.1, Eqs. 2-3).

The heat equation du/dt = Delta_S u becomes, with the (L, M) pair of
:func:`prlearn.mesh.laplacian`, M du/dt = -L u; one backward-Euler step per level,

    (M + (t_{n+1} - t_n) L) u_{n+1} = M u_n,      t_n = sigma_n^2 / 2,

from u at t = 0 (the signal itself). The heat kernel at time t is a Gaussian of standard
deviation sigma = sqrt(2 t), so each level's scale is the length sigma_n.

The ladder is in object units: sigma_j = sigma_max_fraction x R x k^-j with k =
2^(1 / levels_per_octave) and R the surface's radius (:func:`prlearn.mesh.surface_radius`),
from the top (j = 0, about half the object) down to the finest level the mesh resolves,
max(sigma_min_fraction x R, min_edges x mean edge). Anchoring the ladder at the top makes
two triangulations of one surface share every level both resolve, so a keypoint's scale
depends on the shape, not on the vertex count. The seed's ladder (Eqs. 2-3: ``octaves``
octaves up from sigma_0, one mean edge by default) is kept as an explicit option
(``octaves`` set, or ``sigma0`` given as a length).

Every system is symmetric positive definite; the default solver is conjugate gradients with
a Jacobi preconditioner, warm-started from the previous level (the solution changes little
from level to level), which was much faster than a sparse LU per level on large meshes;
where CG does not converge the level and every coarser one (larger steps, no better
conditioned) are solved by sparse LU instead (``solver="cg"``), or always by LU (``solver="lu"``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import LinearOperator, cg, splu

from prlearn.errors import require

log = logging.getLogger(__name__)

SOLVERS = ("cg", "lu")
CG_MAX_ITERATIONS = 2000
#: Diffused levels a ladder needs: three DoG levels, so that one has a level above and below it.
MIN_LEVELS = 4


@dataclass(frozen=True)
class ScaleSpaceConfig:
    """The ladder of diffusion scales: in object units by default, or the seed's edge-based ladder.

    Object units (``octaves`` and ``sigma0`` None): sigma from ``sigma_max_fraction`` x R down
    by factors of 2^(1 / ``levels_per_octave``) to max(``sigma_min_fraction`` x R,
    ``min_edges`` x mean edge), R the surface radius. Seed ladder: ``octaves`` x
    ``levels_per_octave`` DoG levels up from ``sigma0`` (a length; None: ``min_edges`` x the
    mean edge).
    """

    levels_per_octave: int = 3
    sigma_max_fraction: float = 0.5
    sigma_min_fraction: float = 0.02
    min_edges: float = 1.0
    octaves: int | None = None
    sigma0: float | None = None
    solver: str = "cg"
    rtol: float = 1e-6  # CG's relative residual: the same DoG extrema as 1e-8 on the bunny, in 27 % fewer iterations

    def __post_init__(self) -> None:
        require(self.levels_per_octave >= 1, "scale_space.levels_per_octave: must be >= 1")
        require(self.octaves is None or self.octaves >= 1, "scale_space.octaves: must be >= 1")
        require(self.solver in SOLVERS, f"scale_space.solver: must be one of {SOLVERS}, got {self.solver!r}")
        require(self.sigma0 is None or self.sigma0 > 0, "scale_space.sigma0: must be a positive length")
        require(0 < self.sigma_min_fraction < self.sigma_max_fraction,
                "scale_space: need 0 < sigma_min_fraction < sigma_max_fraction "
                f"(got {self.sigma_min_fraction}, {self.sigma_max_fraction})")
        require(self.min_edges > 0, f"scale_space.min_edges: must be > 0, got {self.min_edges}")

    @property
    def object_units(self) -> bool:
        """True when the ladder is set by the object's size (neither ``octaves`` nor ``sigma0`` given)."""
        return self.octaves is None and self.sigma0 is None

    def sigmas(self, mean_edge: float, radius: float) -> np.ndarray:
        """Scales sigma_n [N + 1] (lengths, increasing) for a mesh of this mean edge and surface radius."""
        k = 2.0 ** (1.0 / self.levels_per_octave)
        if not self.object_units:
            sigma0 = self.sigma0 if self.sigma0 is not None else self.min_edges * mean_edge
            return sigma0 * k ** np.arange((self.octaves or 4) * self.levels_per_octave + 1)
        top = self.sigma_max_fraction * radius
        finest = max(self.sigma_min_fraction * radius, self.min_edges * mean_edge)
        count = int(np.floor(np.log(top / finest) / np.log(k) + 1e-9)) + 1
        require(count >= MIN_LEVELS, f"scale_space: the mesh is too coarse for the scale range: its mean edge "
                f"({mean_edge:.3g}) x min_edges leaves {count} levels below {self.sigma_max_fraction} x the radius "
                f"({radius:.3g}); need {MIN_LEVELS} (subdivide the mesh or raise sigma_max_fraction)")
        return top * k ** -np.arange(count)[::-1].astype(float)

    def times(self, mean_edge: float, radius: float) -> np.ndarray:
        """Diffusion times t_n = sigma_n^2 / 2 [N + 1] (length^2)."""
        return 0.5 * self.sigmas(mean_edge, radius) ** 2


@dataclass(frozen=True)
class ScaleSpace:
    """Diffused signals ``levels`` [N + 1, V] at times ``times`` [N + 1]; ``sigmas`` = sqrt(2 t) (lengths).

    ``iterations`` holds the CG iterations of each level (0 with ``solver="lu"``, -1 where CG
    did not converge on it or on a finer level and it was solved by sparse LU).
    """

    levels: np.ndarray
    times: np.ndarray
    iterations: tuple[int, ...] = ()

    @property
    def sigmas(self) -> np.ndarray:
        return np.sqrt(2 * self.times)

    def dog(self) -> np.ndarray:
        """Differences of Gaussians D_n = u_{n+1} - u_n [N, V]."""
        return np.diff(self.levels, axis=0)


def _solve_cg(a: sparse.csr_matrix, b: np.ndarray, x0: np.ndarray, rtol: float) -> tuple[np.ndarray, int]:
    """Jacobi-preconditioned CG from ``x0``; a sparse LU where it does not converge (iterations, or -1 for LU)."""
    inv_diag = 1.0 / a.diagonal()
    preconditioner = LinearOperator(a.shape, matvec=lambda x: inv_diag * x)
    count = [0]

    def callback(_):
        count[0] += 1

    x, info = cg(a, b, x0=x0, rtol=rtol, maxiter=CG_MAX_ITERATIONS, M=preconditioner, callback=callback)
    if info != 0:
        log.info("scale_space: conjugate gradients did not converge in %d iterations; solving this level and the "
                 "coarser ones by sparse LU", CG_MAX_ITERATIONS)
        return splu(a.tocsc()).solve(b), -1
    return x, count[0]


class _StepMatrix:
    """M + dt L for any dt: on L's own sparsity pattern where L stores its whole diagonal (no sparse addition per level)."""

    def __init__(self, stiffness: sparse.spmatrix, mass_diagonal: np.ndarray):
        self.stiffness = sparse.csr_matrix(stiffness, copy=True)
        self.stiffness.sum_duplicates()
        self.stiffness.sort_indices()
        rows = np.repeat(np.arange(self.stiffness.shape[0]), np.diff(self.stiffness.indptr))
        self.diagonal = np.flatnonzero(rows == self.stiffness.indices)
        self.mass_diagonal = np.asarray(mass_diagonal, dtype=float)

    def __call__(self, dt: float) -> sparse.csr_matrix:
        if len(self.diagonal) != self.stiffness.shape[0]:  # a diagonal entry not stored: add the matrices
            return (sparse.diags(self.mass_diagonal) + dt * self.stiffness).tocsr()
        data = dt * self.stiffness.data
        data[self.diagonal] += self.mass_diagonal
        return sparse.csr_matrix((data, self.stiffness.indices, self.stiffness.indptr), shape=self.stiffness.shape)


def build_scale_space(stiffness: sparse.spmatrix, mass: sparse.spmatrix, signal: np.ndarray,
                      times: np.ndarray, solver: str = "cg", rtol: float = 1e-6) -> ScaleSpace:
    """Diffuse ``signal`` [V] to every time of ``times`` (increasing, > 0) by backward Euler steps."""
    u = np.asarray(signal, dtype=float)
    require(u.shape == (stiffness.shape[0],), f"signal: expected one value per vertex ({stiffness.shape[0]}), "
                                               f"got shape {u.shape}")
    require(bool(np.all(np.isfinite(u))), "signal: contains NaN or inf")
    times = np.asarray(times, dtype=float)
    require(bool(np.all(np.diff(times) > 0)) and times[0] > 0, "scale_space: times must increase from > 0")
    m = sparse.csr_matrix(mass)
    step_matrix = _StepMatrix(stiffness, m.diagonal())
    levels, iterations, t_prev = [], [], 0.0
    cg_failed = False
    for t in times:
        a = step_matrix(t - t_prev)
        b = m @ u
        if solver == "lu" or cg_failed:  # the levels after one CG cannot solve are coarser steps: LU at once
            u, its = splu(a.tocsc()).solve(b), (0 if solver == "lu" else -1)
        else:
            u, its = _solve_cg(a, b, u, rtol)
            cg_failed = its == -1
        levels.append(u)
        iterations.append(its)
        t_prev = t
    return ScaleSpace(np.stack(levels), times, tuple(iterations))
