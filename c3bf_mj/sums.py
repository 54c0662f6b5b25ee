"""Matrix products as explicit sums of elementwise products: the same floats on every machine.

numpy's ``@`` calls BLAS, whose kernels (chosen by CPU: ``OPENBLAS_CORETYPE``) order and fuse
the products differently, and a closed loop grows that last bit into a different run. These
sums add the products in index order, one rounding each, as the plain-float paths do.
"""

from __future__ import annotations

import math

import numpy as np


def matvec(A: np.ndarray, x) -> np.ndarray:
    """A (..., n) times x (n,): (...), ``sum_j A[..., j] x[j]`` added from j = 0."""
    xs = [float(v) for v in x]
    if not xs:
        return np.zeros(A.shape[:-1])
    out = A[..., 0] * xs[0]
    for j in range(1, len(xs)):
        out = out + A[..., j] * xs[j]
    return out


def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A (..., n) times B (n, m): (..., m) (a stack of rows times one matrix), added as ``matvec``."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if B.shape[0] == 0:
        return np.zeros(A.shape[:-1] + B.shape[1:])
    out = A[..., 0, None] * B[0]
    for j in range(1, B.shape[0]):
        out = out + A[..., j, None] * B[j]
    return out


def left(M: np.ndarray, S: np.ndarray) -> np.ndarray:
    """M (a, b) times each matrix of the stack S (k, b, c): (k, a, c), added as ``matvec``."""
    return np.swapaxes(matmul(np.swapaxes(S, -1, -2), M.T), -1, -2)


def dot(a, b) -> float:
    """a (n,) . b (n,) as a float, added from index 0."""
    total = 0.0
    for p, q in zip(np.asarray(a, dtype=float).tolist(), np.asarray(b, dtype=float).tolist()):
        total += p * q
    return total


def norm(a) -> float:
    """The Euclidean length of a (n,): ``sqrt(dot(a, a))`` (numpy's 1-D norm calls BLAS)."""
    return math.sqrt(dot(a, a))
