"""The self-contained HTML report of ``slipdamp reproduce`` (html.py) and the tables it
shares with a study's tables.md (tables.py)."""

from .html import CaseInfo, NonlinearModes, ReportContext, Verification, write_report
from .tables import Table, tables_markdown

__all__ = [
    "CaseInfo", "NonlinearModes", "ReportContext", "Table", "Verification", "tables_markdown",
    "write_report",
]
