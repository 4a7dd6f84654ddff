"""Stubs of nbv.se3: xi = [rho; phi] (6,), T a rigid (4, 4) transform."""

import numpy as np
import numpy.typing as npt

def exp(xi: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(6,) -> (4, 4)."""

def log(t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(4, 4) -> (6,)."""

def adjoint(t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(4, 4) -> (6, 6) over [rho; phi]."""
