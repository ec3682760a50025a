"""Type aliases of the package's annotations."""

from __future__ import annotations

from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

#: float64 samples: the arrays of states, kernels and reports
FloatArray: TypeAlias = NDArray[np.float64]

#: a validated document or one of its blocks: a record whose attributes are made at run time from
#: its format's Block (:mod:`jumpcheck.formats._spec`), so no static type can name its fields
Document: TypeAlias = Any
