"""Where the editor's diagnostics go: a log file, and the terminal only with ``--verbose``.

VTK reports warnings and errors on its own (an output window that prints to
the terminal, and a logger that writes coloured lines to stderr), and so do
Python's ``warnings``. None of that is for an artist, so all of it goes to
the ``quadfill`` logger, which writes to a log file in the user's data
folder; ``quadfill --verbose`` shows it on the terminal as well.
"""

from __future__ import annotations

import logging
import logging.handlers
import sys
from pathlib import Path

__all__ = ["setup_logging", "default_log_path", "LOGGER_NAME"]

LOGGER_NAME = "quadfill"
_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"
# Kept alive for as long as the process: VTK holds a raw pointer to the output window.
_vtk_window = None


def default_log_path() -> Path:
    """The log file: ``quadfill.log`` in the user's data folder for quadfill.

    That is ``~/.local/share/quadfill/quadfill.log`` on Linux.  The folder is
    built from the generic data location rather than the application's own,
    because logging starts before the ``QApplication`` (and its name) exists.
    """
    from PySide6.QtCore import QStandardPaths

    folder = QStandardPaths.writableLocation(QStandardPaths.GenericDataLocation) or str(Path.home())
    return Path(folder) / LOGGER_NAME / "quadfill.log"


def _route_vtk(logger: logging.Logger, verbose: bool) -> None:
    """Send VTK's output window to ``logger`` and silence VTK's own stderr logger."""
    global _vtk_window
    import vtkmodules.vtkCommonCore as vtk_core
    from vtkmodules.util import vtkConstants
    from vtkmodules.util.misc import calldata_type

    window = vtk_core.vtkOutputWindow()
    window.SetDisplayModeToNever()  # it still tells its observers
    levels = {"ErrorEvent": logging.ERROR, "WarningEvent": logging.WARNING, "TextEvent": logging.INFO}

    def forward(level):
        @calldata_type(vtkConstants.VTK_STRING)
        def callback(obj, event, text):
            logger.log(level, "VTK: %s", str(text).strip())

        return callback

    for event, level in levels.items():
        window.AddObserver(event, forward(level))
    vtk_core.vtkOutputWindow.SetInstance(window)
    _vtk_window = window
    # VTK's loguru-based logger prints to stderr by itself.
    vtk_core.vtkLogger.SetStderrVerbosity(vtk_core.vtkLogger.VERBOSITY_WARNING if verbose
                                          else vtk_core.vtkLogger.VERBOSITY_OFF)


def setup_logging(verbose: bool = False, log_file: Path | None = None) -> logging.Logger:
    """Route VTK's and Python's warnings to the ``quadfill`` logger and set up its outputs.

    Parameters
    ----------
    verbose : bool
        Also print everything logged (INFO and up) to stderr.
    log_file : path-like, optional
        The log file (by default :func:`default_log_path`); if it cannot be
        written, logging goes on without it.

    Returns
    -------
    logging.Logger
        The ``quadfill`` logger.
    """
    # The outputs hang on the root logger, so that the editor's own lines, Python's warnings and what
    # libraries log (pyvista reports a reader's VTK errors with logging.error, which on a root logger
    # without a handler prints to stderr by itself) all reach the same place.
    root = logging.getLogger()
    for handler in list(root.handlers):
        root.removeHandler(handler)
        handler.close()
    path = Path(log_file) if log_file is not None else default_log_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        file_handler = logging.handlers.RotatingFileHandler(path, maxBytes=1_000_000, backupCount=1,
                                                            encoding="utf-8")
        file_handler.setFormatter(logging.Formatter(_FORMAT))
        root.addHandler(file_handler)
    except OSError:
        pass
    if verbose:
        stream = logging.StreamHandler(sys.stderr)
        stream.setFormatter(logging.Formatter(_FORMAT))
        root.addHandler(stream)
    if not root.handlers:
        root.addHandler(logging.NullHandler())  # else Python's last resort prints warnings to stderr
    logging.captureWarnings(True)
    logger = logging.getLogger(LOGGER_NAME)
    logger.setLevel(logging.INFO)
    logger.propagate = True
    _route_vtk(logger, verbose)
    return logger
