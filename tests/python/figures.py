"""What every figure hmmotion saves must be (issue 20): a PNG of at least 150 dpi and a readable size."""

from PIL import Image


def check_png(path, min_dpi: int = 150, min_size=(400, 250)) -> None:
    with Image.open(path) as im:
        assert im.format == "PNG", f"{path}: {im.format}"
        dpi = im.info.get("dpi", (0, 0))
        assert min(dpi) >= min_dpi - 0.5, f"{path}: saved at {dpi} dpi, expected >= {min_dpi}"
        assert im.size[0] >= min_size[0] and im.size[1] >= min_size[1], f"{path}: {im.size} px"
