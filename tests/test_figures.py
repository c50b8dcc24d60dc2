"""The validation figures (``python -m gear_env.figures``): every figure is written, valid and not blank."""

import matplotlib.image as mpimg
import numpy as np

from gear_env.figures.__main__ import main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURES = (
    "fig01_retraction_geometry",
    "fig02_retraction_force",
    "fig05_06_actuator_simple",
    "fig07_08_actuator_compressible",
    "fig09_actuator_pressure",
    "fig10_spring_force",
    "fig11_constant_velocity",
    "fig13_18_lumped_mass",
    "fig21_drop_force_stroke",
    "fig22_drop_stroke",
    "fig23_drop_ground_force",
    "fig24_drop_ground_force_weight",
    "fig25_drop_gas_pressure",
    "fig26_drop_pressure_ratio",
    "in_service_drop",
)


def test_every_figure_is_written_and_not_blank(tmp_path, capsys):
    out = tmp_path / "figures"
    main(["--out", str(out)])
    paths = sorted(out.glob("*.png"))
    printed = capsys.readouterr().out
    # The paper's figures by number, and the in-service drop's.
    assert [p.name for p in paths] == [f"{name}.png" for name in FIGURES]
    for path in paths:
        assert str(path) in printed
        assert path.read_bytes()[:8] == PNG_SIGNATURE, path
        assert path.stat().st_size > 20_000, f"{path.name}: only {path.stat().st_size} bytes"
        image = mpimg.imread(path)
        height, width = image.shape[:2]
        assert width >= 600 and height >= 400, f"{path.name}: {width}x{height}"
        assert float(np.std(image[..., :3])) > 0.0, f"{path.name} is blank"
    assert "peak ground force 2.96 W" in printed
