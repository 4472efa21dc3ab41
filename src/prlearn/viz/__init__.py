"""Plots and pictures: contact sheets of datasets, result figures."""

from prlearn.viz.contact_sheet import contact_sheet

__all__ = ["contact_sheet"]
