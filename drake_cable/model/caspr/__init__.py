"""Importing CASPR's XML robot models into drake-cable's model format (``models/README.md``,
"Importing from CASPR"); the command ``drake-cable import caspr FOLDER --out FILE.yaml``."""

from drake_cable.model.caspr.folder_import import ImportReport, find_model_files, import_caspr_folder
from drake_cable.model.caspr.xml_node import CasprImportError

__all__ = ["CasprImportError", "ImportReport", "find_model_files", "import_caspr_folder"]
