import pytest

from prlearn.errors import PrlearnError
from prlearn.learn.training import bins_to_train, trainer_settings

CFG = {"trainer": {"max_epochs": 9, "accelerator": "cpu"}, "warm_start": True, "warm_epochs": 4,
       "bins": [{}] * 5}


def test_warm_started_bins_train_warm_epochs_and_bin_0_max_epochs():
    assert trainer_settings(CFG, 0) == {"max_epochs": 9, "accelerator": "cpu"}
    assert [trainer_settings(CFG, k)["max_epochs"] for k in range(1, 5)] == [4, 4, 4, 4]
    assert CFG["trainer"]["max_epochs"] == 9  # the run config is not changed


def test_without_warm_start_or_warm_epochs_every_bin_trains_max_epochs():
    assert trainer_settings({**CFG, "warm_start": False}, 3)["max_epochs"] == 9
    assert trainer_settings({**CFG, "warm_epochs": None}, 3)["max_epochs"] == 9


@pytest.mark.parametrize("bad", [0, -2, 2.5, "four", True])
def test_bad_warm_epochs_is_a_one_line_error(bad):
    with pytest.raises(PrlearnError, match="warm_epochs"):
        trainer_settings({**CFG, "warm_epochs": bad}, 1)


def test_bins_to_train():
    assert bins_to_train({**CFG, "bin": "all"}) == [0, 1, 2, 3, 4]
    assert bins_to_train({**CFG, "bin": 2}) == [2]
    with pytest.raises(PrlearnError, match="bin"):
        bins_to_train({**CFG, "bin": 5})
