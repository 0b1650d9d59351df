"""OpenSim 4 models (``.osim``) in and out: :func:`import_osim` and :func:`export_osim`."""

from ligsim.io.osim_export import export_osim
from ligsim.io.osim_import import ExportReport, ImportReport, import_osim

__all__ = ["ExportReport", "ImportReport", "export_osim", "import_osim"]
