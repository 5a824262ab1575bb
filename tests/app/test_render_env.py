"""The rendering environment the editor's GUI tests stand on.

If these fail, every other GUI test's failure is noise: a missing system
library, Qt falling back to the offscreen platform (which renders the VTK
widget blank) or no virtual X server. ``scripts/bootstrap`` is what sets
these up.
"""
import numpy as np
import pyvista as pv
from pyvistaqt import QtInteractor
from PySide6.QtWidgets import QApplication


def test_qt_runs_on_a_real_x_server(qapp):
    # pytest-xvfb starts Xvfb; "offscreen" or "minimal" here would mean
    # the viewport renders nothing and screenshot tests compare blanks.
    assert QApplication.platformName() == "xcb"


def test_qt_interactor_renders_pixels(qtbot):
    plotter = QtInteractor(multi_samples=0)
    qtbot.addWidget(plotter)
    plotter.resize(160, 120)
    plotter.show()
    qtbot.waitExposed(plotter)
    plotter.set_background("black")
    plotter.add_mesh(pv.Sphere(radius=1.0), color="red", lighting=False)
    plotter.reset_camera()
    img = plotter.screenshot(return_img=True)
    plotter.close()
    red = (img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] < 60)
    # A unit sphere framed by reset_camera covers a good share of the view.
    assert 0.15 < red.mean() < 0.9, red.mean()
    # The background stays black where the sphere is not.
    assert np.all(img[0, 0] < 30)
