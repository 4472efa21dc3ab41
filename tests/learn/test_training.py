import pytest

from prlearn.config.learning import bins_to_train, train_settings
from prlearn.errors import PrlearnError
from tests.composed import composed

BASE = ("trainer.max_epochs=9", "warm_epochs=4", "warm_start=true")


def test_warm_started_bins_train_warm_epochs_and_bin_0_max_epochs():
    settings = train_settings(composed("train", *BASE))
    assert [settings.epochs(k) for k in range(5)] == [9, 4, 4, 4, 4]
    assert settings.trainer["max_epochs"] == 9  # the run config is not changed


def test_without_warm_start_or_warm_epochs_every_bin_trains_max_epochs():
    assert train_settings(composed("train", *BASE, "warm_start=false")).epochs(3) == 9
    assert train_settings(composed("train", *BASE, "warm_epochs=null")).epochs(3) == 9


@pytest.mark.parametrize("bad", ["0", "-2", "2.5", "four", "true"])
def test_bad_warm_epochs_is_a_one_line_error(bad):
    with pytest.raises(PrlearnError, match="warm_epochs"):
        train_settings(composed("train", f"warm_epochs={bad}"))


def test_bins_to_train():
    cfg = composed("train")
    assert bins_to_train({**cfg, "bin": "all"}) == (0, 1, 2, 3, 4)
    assert bins_to_train({**cfg, "bin": 2}) == (2,)
    with pytest.raises(PrlearnError, match="bin"):
        bins_to_train({**cfg, "bin": 5})
