"""SE(3) maps on numpy arrays, from pose-belief: ``exp``, ``log``, ``adjoint``.

xi = [rho; phi] (6,), translation first; T is a rigid 4x4 transform.
``exp(xi) = (Exp(phi), V(phi) @ rho)``; ``adjoint(T) = [[R, [t]x R], [0, R]]``
so that ``T @ exp(xi) @ inv(T) == exp(adjoint(T) @ xi)``.
"""

from ._nbv import se3 as _se3

exp = _se3.exp
log = _se3.log
adjoint = _se3.adjoint

__all__ = ["adjoint", "exp", "log"]
