"""The states of a contact pair and their codes (int8 in records and kernels).

========  ====  ==========================================================
state     code  meaning
========  ====  ==========================================================
open      0     g_N >= 0: no force, the elastic slip is reset
stick     1     closed, the trial traction lies inside the Coulomb cone
slip      2     closed, the traction is on the cone (Coulomb, return mapping)
========  ====  ==========================================================

The codes index ``contact/state_counts`` of results.h5 (docs/results-format.md).
"""

from __future__ import annotations

OPEN, STICK, SLIP = 0, 1, 2

#: state names in code order (the ``state`` coordinate of the record)
STATE_NAMES = ("open", "stick", "slip")
