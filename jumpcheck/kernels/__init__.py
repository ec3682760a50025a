"""The jump conditions as pure vectorized numpy functions of one-sided limits.

One module per body, each function citing the seed paper's equation label:

- :mod:`~jumpcheck.kernels.string`: the inextensible string (``stringaction``);
- :mod:`~jumpcheck.kernels.sheet`: the inextensible sheet's line discontinuity;
- :mod:`~jumpcheck.kernels.elastica`: the elastica (``elasticalagrangiandensity``);
- :mod:`~jumpcheck.kernels.tip`: the point balances at a sheet's tip (``generalL``);
- :mod:`~jumpcheck.kernels.supplies`: the supplies P, E, D, A and G that every body derives
  from its brackets (docs/reference/spec.md §3).

A side kernel takes a side's named arrays (keywords) and returns a
:class:`~jumpcheck.kernels._jump.Term`; the bracket of a jump condition is the
difference of the plus and minus Terms. Kernels import nothing of jumpcheck
but each other: no I/O, no body, no document (the layering test holds them to
it). Importing this package imports none of its modules.
"""

__all__ = ["elastica", "sheet", "string", "supplies", "tip"]
