"""The paper's strut and drop-test figures: every PNG is written, valid and not blank."""

import matplotlib.image as mpimg
import numpy as np

from gear_env.figures import strut as strut_figures

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_strut_figures_are_written_and_not_blank(tmp_path):
    paths = strut_figures.write_all(tmp_path / "figures")
    assert len(paths) == len(strut_figures.FIGURES)
    assert len({path.name for path in paths}) == len(paths)
    for path in paths:
        assert path.exists(), path
        assert path.parent == tmp_path / "figures"
        assert path.read_bytes()[:8] == PNG_SIGNATURE, path
        assert path.stat().st_size > 20_000, f"{path.name}: only {path.stat().st_size} bytes"
        image = mpimg.imread(path)
        height, width = image.shape[:2]
        assert width >= 800 and height >= 500, f"{path.name}: {width}x{height}"
        assert float(np.std(image[..., :3])) > 0.0, f"{path.name} is blank"
