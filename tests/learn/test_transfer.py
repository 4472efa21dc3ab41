"""Which classes the images of another mesh of an object are taken for."""

import numpy as np

from prlearn.learn.transfer import taken_for


def test_taken_for_lists_each_objects_most_frequent_predictions_with_shares():
    names = ("bennu", "steins", "gaspra", "itokawa")
    objects = np.array(["bennu"] * 5 + ["itokawa"] * 4)
    predicted = np.array([1, 0, 1, 2, 1, 2, 2, 3, 2])
    rows = taken_for(objects, predicted, names, top=3)
    assert rows == [
        {"object": "bennu", "taken_for": "steins", "count": 3, "share": 0.6},
        {"object": "bennu", "taken_for": "bennu", "count": 1, "share": 0.2},  # ties: catalog order
        {"object": "bennu", "taken_for": "gaspra", "count": 1, "share": 0.2},
        {"object": "itokawa", "taken_for": "gaspra", "count": 3, "share": 0.75},
        {"object": "itokawa", "taken_for": "itokawa", "count": 1, "share": 0.25},  # no class it is never taken for
    ]
    assert [r["taken_for"] for r in taken_for(objects, predicted, names, top=1)] == ["steins", "gaspra"]
