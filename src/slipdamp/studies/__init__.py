"""Parametric studies: study files (spec.py), the built-in studies (builtin.py), the
comparison of a finished study (compare.py) and the paper's findings beside ours
(findings.py).  Running a study's cases is the study job (slipdamp.jobs.study)."""

from .builtin import BUILTIN, builtin_study
from .compare import CaseResult, Comparison, compare, load_results
from .findings import Finding, all_findings, table_1
from .spec import CaseSpec, Study, load_study, study_from_dict

__all__ = [
    "BUILTIN",
    "CaseResult",
    "CaseSpec",
    "Comparison",
    "Finding",
    "Study",
    "all_findings",
    "builtin_study",
    "compare",
    "load_results",
    "load_study",
    "study_from_dict",
    "table_1",
]
