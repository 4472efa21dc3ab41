"""Monocular pose tracking with sparse 3D key-feature models (seed 001): target, key features, scenarios,
image features, the EPnP tracker and its evaluation."""
