"""The validation figures (``python -m gear_env.figures``): every figure is written, valid and not blank."""

import matplotlib.image as mpimg
import numpy as np

from gear_env.figures import retraction as retraction_figures
from gear_env.figures import strut as strut_figures
from gear_env.figures.__main__ import main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_every_figure_is_written_and_not_blank(tmp_path, capsys):
    out = tmp_path / "figures"
    main(["--out", str(out)])
    paths = sorted(out.glob("*.png"))
    printed = capsys.readouterr().out
    expected = len(strut_figures.FIGURES) + len(retraction_figures.write_all(tmp_path / "again")) + 1  # in service
    assert len(paths) == expected
    assert out / "in_service_drop.png" in paths
    for path in paths:
        assert str(path) in printed
        assert path.read_bytes()[:8] == PNG_SIGNATURE, path
        assert path.stat().st_size > 20_000, f"{path.name}: only {path.stat().st_size} bytes"
        image = mpimg.imread(path)
        height, width = image.shape[:2]
        assert width >= 600 and height >= 400, f"{path.name}: {width}x{height}"
        assert float(np.std(image[..., :3])) > 0.0, f"{path.name} is blank"
    assert "peak ground force 2.96 W" in printed
