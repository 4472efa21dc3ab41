"""Shared fixtures of the pose tests: the mock-up, its manual model and a small camera."""

import os

import pytest

from prlearn.pose.keyfeatures import manual_model
from prlearn.pose.scenario import CameraConfig, ScenarioConfig, ground_truth
from prlearn.pose.target import deos_like_target


@pytest.fixture(scope="module")
def small_scene():
    """The mock-up (coarse mesh), its manual model, a 512 px camera, its visibility, 11 s of approach from 5 m, the
    variant."""
    from prlearn.pose.tracker import Visibility
    from prlearn.render.scene import object_scene
    from prlearn.render.variant import use_variant

    variant = use_variant(os.environ.get("PRLEARN_TEST_VARIANT", "auto"))
    target, geometry = deos_like_target(max_edge_m=0.1)
    camera = CameraConfig(render_width=512).camera()
    truth = ground_truth(ScenarioConfig("approach", frame_rate_hz=1.0, duration_s=11.0, start_range_m=5.0))
    return target, manual_model(geometry), camera, Visibility(object_scene(target), 0.02), truth, variant
