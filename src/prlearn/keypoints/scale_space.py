r"""Scale space of a vertex signal on a mesh by implicit heat diffusion (seed 000, section 2.1, Eqs. 2-3).

The heat equation du/dt = Delta_S u becomes, with the (L, M) pair of
:func:`prlearn.mesh.laplacian`, M du/dt = -L u; one backward-Euler step per level,

    (M + (t_{n+1} - t_n) L) u_{n+1} = M u_n,      t_{n+1} = k^2 t_n,   k = 2^(1 / levels_per_octave),

from u at t = 0 (the signal itself) to t_0 = sigma_0^2 / 2 and then up the ladder. The
heat kernel at time t is a Gaussian of standard deviation sigma = sqrt(2 t), so each level's
scale is reported as the length sigma_n = sqrt(2 t_n). Every system is symmetric positive
definite; the default solver is conjugate gradients with a Jacobi preconditioner, warm-
started from the previous level (the solution changes little from level to level), which
was much faster than a sparse LU per level on large meshes (both are here, ``solver``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import LinearOperator, cg, splu

from prlearn.errors import require

SOLVERS = ("cg", "lu")


@dataclass(frozen=True)
class ScaleSpaceConfig:
    """Ladder of the scale space: ``octaves`` x ``levels_per_octave`` DoG levels from ``sigma0``.

    ``sigma0`` is a length; ``None`` means ``sigma0_edges`` x the mean edge length.
    """

    octaves: int = 4
    levels_per_octave: int = 3
    sigma0: float | None = None
    sigma0_edges: float = 1.0
    solver: str = "cg"
    rtol: float = 1e-8

    def __post_init__(self) -> None:
        require(self.octaves >= 1 and self.levels_per_octave >= 1, "scale_space: octaves and levels_per_octave >= 1")
        require(self.solver in SOLVERS, f"scale_space.solver: must be one of {SOLVERS}, got {self.solver!r}")
        require(self.sigma0 is None or self.sigma0 > 0, "scale_space.sigma0: must be a positive length")

    @property
    def num_levels(self) -> int:
        """Number of diffused levels u_0 .. u_N (N + 1 = DoG levels + 1)."""
        return self.octaves * self.levels_per_octave + 1

    def times(self, mean_edge: float) -> np.ndarray:
        """Diffusion times t_n [N + 1] (length^2)."""
        sigma0 = self.sigma0 if self.sigma0 is not None else self.sigma0_edges * mean_edge
        k2 = 2.0 ** (2.0 / self.levels_per_octave)
        return 0.5 * sigma0**2 * k2 ** np.arange(self.num_levels)


@dataclass(frozen=True)
class ScaleSpace:
    """Diffused signals ``levels`` [N + 1, V] at times ``times`` [N + 1]; ``sigmas`` = sqrt(2 t) (lengths)."""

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
    inv_diag = 1.0 / a.diagonal()
    preconditioner = LinearOperator(a.shape, matvec=lambda x: inv_diag * x)
    count = [0]

    def callback(_):
        count[0] += 1

    x, info = cg(a, b, x0=x0, rtol=rtol, maxiter=2000, M=preconditioner, callback=callback)
    require(info == 0, f"scale_space: conjugate gradients did not converge ({info}); try solver=lu")
    return x, count[0]


def build_scale_space(stiffness: sparse.spmatrix, mass: sparse.spmatrix, signal: np.ndarray,
                      times: np.ndarray, solver: str = "cg", rtol: float = 1e-8) -> ScaleSpace:
    """Diffuse ``signal`` [V] to every time of ``times`` (increasing, > 0) by backward Euler steps."""
    u = np.asarray(signal, dtype=float)
    require(u.shape == (stiffness.shape[0],), f"signal: expected one value per vertex ({stiffness.shape[0]}), "
                                               f"got shape {u.shape}")
    require(bool(np.all(np.isfinite(u))), "signal: contains NaN or inf")
    times = np.asarray(times, dtype=float)
    require(bool(np.all(np.diff(times) > 0)) and times[0] > 0, "scale_space: times must increase from > 0")
    m = sparse.csr_matrix(mass)
    l_mat = sparse.csr_matrix(stiffness)
    levels, iterations, t_prev = [], [], 0.0
    for t in times:
        a = (m + (t - t_prev) * l_mat).tocsc() if solver == "lu" else (m + (t - t_prev) * l_mat).tocsr()
        b = m @ u
        if solver == "lu":
            u, its = splu(a).solve(b), 0
        else:
            u, its = _solve_cg(a, b, u, rtol)
        levels.append(u)
        iterations.append(its)
        t_prev = t
    return ScaleSpace(np.stack(levels), times, tuple(iterations))
