"""Interoperability with the tools of the field: CalculiX/ABAQUS input decks (inp.py) and
ccx runs (ccx.py), UFF 58 files (uff.py), ParaView VTU series (vtk.py)."""

from .ccx import read_frequencies, read_mode_shapes, read_node_print, run_ccx
from .inp import inp_text, write_inp

__all__ = [
    "inp_text",
    "read_frequencies",
    "read_mode_shapes",
    "read_node_print",
    "run_ccx",
    "write_inp",
]
