"""Choosing Mitsuba's variant: CUDA where a GPU works, the vectorised LLVM CPU variant where a
usable libLLVM is present, else the scalar CPU variant with one warning.

drjit 1.5 crashes in the JIT with LLVM 14 and 15 (seen on Debian 12), so those versions
are treated as absent; Debian's ``libllvm19`` works. Set ``DRJIT_LIBLLVM_PATH`` to pick a
specific libLLVM.
"""

from __future__ import annotations

import functools
import warnings

import drjit as dr
import mitsuba as mi

from prlearn.errors import require

VARIANTS = ("auto", "cuda_ad_rgb", "llvm_ad_rgb", "scalar_rgb")
_BROKEN_LLVM_MAJORS = (14, 15)


def _llvm_usable() -> bool:
    if not dr.has_backend(dr.JitBackend.LLVM):
        return False
    try:
        major = dr.detail.llvm_version()[0]
    except Exception:  # noqa: BLE001 - older drjit without the query: trust the backend
        return True
    return major not in _BROKEN_LLVM_MAJORS


def _cuda_usable() -> bool:
    return "cuda_ad_rgb" in mi.variants() and dr.has_backend(dr.JitBackend.CUDA)


@functools.cache
def resolve_variant(requested: str = "auto") -> str:
    """The Mitsuba variant to use for ``requested`` ('auto' or a variant name); warns once on scalar fallback."""
    require(requested in VARIANTS, f"render.variant: must be one of {VARIANTS}, got {requested!r}")
    if requested == "cuda_ad_rgb":
        require(_cuda_usable(), "render.variant: cuda_ad_rgb requested but no usable CUDA device")
        return requested
    if requested == "llvm_ad_rgb":
        require(_llvm_usable(), "render.variant: llvm_ad_rgb requested but no usable libLLVM "
                "(install libllvm19; LLVM 14/15 crash drjit)")
        return requested
    if requested == "scalar_rgb":
        return requested
    if _cuda_usable():
        return "cuda_ad_rgb"
    if _llvm_usable():
        return "llvm_ad_rgb"
    warnings.warn("prlearn: no usable libLLVM (apt-get install libllvm19); falling back to Mitsuba's "
                  "scalar_rgb variant, which is 5-10x slower", RuntimeWarning, stacklevel=2)
    return "scalar_rgb"


def use_variant(requested: str = "auto") -> str:
    """Resolve and activate a Mitsuba variant (and register prlearn's plugins for it); returns its name."""
    from prlearn.render.lommel_seeliger import register

    variant = resolve_variant(requested)
    if mi.variant() != variant:
        mi.set_variant(variant)
    register()
    return variant


def is_vectorized(variant: str) -> bool:
    """Whether ``variant`` traces wide arrays of rays at once (LLVM or CUDA) rather than one ray per call."""
    return not variant.startswith("scalar")
