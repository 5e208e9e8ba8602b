"""The README's screenshots come from `python -m skyspec.gcs.window.screenshots` (under Xvfb for the
committed ones): regenerated here offscreen through the whole flow, none of them blank."""
import os

import numpy as np
import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
from PySide6.QtGui import QImage

from skyspec.gcs.window.screenshots import shoot

from locations import ROOT

pytestmark = pytest.mark.sitl


def pixels(path) -> np.ndarray:
    img = QImage(str(path)).convertToFormat(QImage.Format_RGB888)
    a = np.frombuffer(img.constBits(), np.uint8, img.sizeInBytes()).reshape(img.height(), img.bytesPerLine())
    return a[:, :img.width() * 3].reshape(img.height(), img.width(), 3)


def test_screenshots_are_regenerated_and_not_blank(qtbot, tmp_path):
    saved = shoot(tmp_path, sitl_speed=10.0)
    committed = sorted(p.name for p in (ROOT / "docs" / "screenshots").glob("*.png"))
    assert sorted(p.name for p in saved) == committed
    previous = None
    for p in saved:
        a = pixels(p)
        assert a.shape[0] > 600 and a.shape[1] > 1000, p.name
        colours = np.unique(a.reshape(-1, 3)[::7], axis=0)
        assert len(colours) > 200 and a.std() > 20, f"{p.name} looks blank"
        if previous is not None:
            assert a.shape != previous.shape or np.abs(a.astype(int) - previous).mean() > 0.5, f"{p.name} = previous"
        previous = a.astype(int)
