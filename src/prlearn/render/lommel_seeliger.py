"""The Lommel-Seeliger BSDF as a Mitsuba plugin (``type: lommel_seeliger``), usable on any mesh.

Lommel-Seeliger law (single scattering in a particulate medium; Hapke, "Theory of
Reflectance and Emittance Spectroscopy", 2nd ed., 2012, eq. 9.17 with isotropic phase
function): the reflected radiance is

    L = F * (w / 4 pi) * mu0 / (mu0 + mu),

with F the incident irradiance normal to the sun, mu0 = cos(incidence), mu = cos(emission)
and w the single-scattering albedo. As a BRDF, f = (w / 4 pi) / (mu0 + mu); Mitsuba's
``eval`` returns f * mu0. Sampling is cosine-weighted over the hemisphere.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

_REGISTERED: set[str] = set()


def _plugin_class() -> type:
    """The plugin class, subclassing the *active* variant's ``mi.BSDF`` (each variant has its own)."""

    class LommelSeeliger(mi.BSDF):
        """Mitsuba BSDF for the Lommel-Seeliger law; parameter ``albedo`` (single-scattering albedo w, default 0.5)."""

        def __init__(self, props):
            super().__init__(props)
            self.albedo = props.get("albedo", 0.5)
            self.m_components = [mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.FrontSide]
            self.m_flags = self.m_components[0]

        def _value(self, si, wo, active):
            mu, mu0 = mi.Frame3f.cos_theta(si.wi), mi.Frame3f.cos_theta(wo)
            lit = active & (mu > 0) & (mu0 > 0)
            value = self.albedo / (4 * dr.pi) * mu0 / dr.maximum(mu0 + mu, 1e-7)
            return dr.select(lit, value, 0.0), lit

        def eval(self, ctx, si, wo, active=True):
            value, _ = self._value(si, wo, active)
            return mi.Color3f(value)

        def pdf(self, ctx, si, wo, active=True):
            return dr.select(mi.Frame3f.cos_theta(si.wi) > 0, mi.warp.square_to_cosine_hemisphere_pdf(wo), 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def sample(self, ctx, si, sample1, sample2, active=True):
            wo = mi.warp.square_to_cosine_hemisphere(sample2)
            pdf = mi.warp.square_to_cosine_hemisphere_pdf(wo)
            value, lit = self._value(si, wo, active)
            bs = mi.BSDFSample3f()
            bs.wo, bs.pdf, bs.eta = wo, pdf, 1.0
            bs.sampled_type = mi.UInt32(+mi.BSDFFlags.DiffuseReflection)
            bs.sampled_component = mi.UInt32(0)
            return bs, mi.Color3f(dr.select(lit & (pdf > 0), value / dr.maximum(pdf, 1e-12), 0.0))

        def traverse(self, callback):
            callback.put("albedo", self.albedo, mi.ParamFlags.NonDifferentiable)

        def to_string(self):
            return f"LommelSeeliger[albedo={self.albedo}]"

    return LommelSeeliger


def register() -> None:
    """Register ``lommel_seeliger`` with Mitsuba for the active variant (idempotent)."""
    variant = mi.variant()
    if variant not in _REGISTERED:
        plugin = _plugin_class()
        mi.register_bsdf("lommel_seeliger", lambda props: plugin(props))
        _REGISTERED.add(variant)
