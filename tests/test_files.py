"""Atomic writes: whole files or nothing, with ordinary permissions; PNG images read back as written."""

import os

import numpy as np
import pytest
from PIL import Image

from prlearn.errors import PrlearnError
from prlearn.files import FILE_MODE, atomic_write_text, atomic_writer, png_bytes, read_png, write_png


def test_atomic_writes_get_the_permissions_open_would_give(tmp_path):
    atomic_write_text(tmp_path / "shared.txt", "hello")
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "shared.txt").stat().st_mode & 0o777 == FILE_MODE == 0o666 & ~mask


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "report.json"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_writer(target, "w") as f:
        f.write("half")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old" and list(tmp_path.iterdir()) == [target]


@pytest.mark.parametrize("image", [
    np.arange(64 * 48, dtype=np.uint16).reshape(48, 64) * 21,                  # 16-bit greyscale, full range
    np.arange(30 * 20, dtype=np.uint8).reshape(20, 30),                        # 8-bit greyscale (masks)
    np.random.default_rng(0).integers(0, 256, (12, 16, 3), dtype=np.uint8),     # 8-bit RGB (figures)
], ids=["uint16", "uint8", "rgb"])
def test_png_round_trip_keeps_every_value_and_the_channel_order(tmp_path, image):
    write_png(tmp_path / "a.png", image)
    back = read_png(tmp_path / "a.png")
    assert back.dtype == image.dtype and np.array_equal(back, image)


def test_a_png_written_elsewhere_reads_the_same(tmp_path):
    image = np.random.default_rng(1).integers(0, 65536, (20, 24), dtype=np.uint16)
    Image.fromarray(image).save(tmp_path / "pil.png")  # Pillow's encoder, mode I;16
    assert np.array_equal(read_png(tmp_path / "pil.png"), image)


@pytest.mark.parametrize("content, says", [(None, "No such file"), (b"", "not a PNG"), (b"GIF89a....", "not a PNG"),
                                           ("truncated", "truncated or corrupt")])
def test_an_unreadable_png_is_a_one_line_error_naming_the_file(tmp_path, content, says):
    path = tmp_path / "bad.png"
    if content == "truncated":
        write_png(path, np.full((32, 32), 1000, dtype=np.uint16))
        content = path.read_bytes()[: len(path.read_bytes()) // 2]
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(PrlearnError, match=says) as err:
        read_png(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_png_bytes_refuses_what_it_cannot_store():
    with pytest.raises(TypeError, match="uint8 or uint16"):
        png_bytes(np.zeros((4, 4), dtype=np.float32))
    with pytest.raises(TypeError, match="shape"):
        png_bytes(np.zeros((4, 4, 2), dtype=np.uint8))
