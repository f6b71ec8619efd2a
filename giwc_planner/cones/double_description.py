# Copyright 2026 The giwc_planner Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Span-to-face and face-to-span conversion of polyhedral cones, through cddlib.

Cones here are ``{x : U x <= 0}`` (face form, rows of ``U``) or ``{V lambda : lambda >= 0}``
(span form, columns of ``V``). cddlib writes a cone's H-representation as rows ``[b, -A]``
for ``A x <= b`` and its V-representation as rows ``[t, v]`` with ``t = 0`` for rays, so a
face row ``u`` is stored as ``[0, -u]`` and a generator ``v`` as ``[0, v]``. Rows in cddlib's
``lin_set`` are equalities (H) or lines (V); they are returned here as pairs of opposite
rows or columns, never dropped.

Two arithmetics: ``'float'`` (fast; may fail loudly with "numerical inconsistency" or
silently on nearly degenerate input, so callers must verify) and ``'exact'`` (GMP rationals;
inputs are scaled and rounded to integers first, see :func:`compute_integer_generators`).
"""

from fractions import Fraction
from typing import Optional

import cdd
import cdd.gmp
import numpy as np

from ..exceptions import ConeError

#: Bits kept when rounding unit-norm generators to integers for exact arithmetic.
EXACT_BITS = 24


def _rows_to_vectors(matrix, rays_only: bool = False) -> np.ndarray:
    """
    Convert a cdd matrix to float vectors (leading constant removed).

    Rows of ``lin_set`` (equalities or lines) come out as two opposite rows. With
    ``rays_only``, rows whose leading entry is not zero (points) are skipped.
    """
    if not len(matrix.array):
        return np.zeros((0, 0))
    rows = np.array(matrix.array, dtype=float).reshape(len(matrix.array), -1)
    if not matrix.lin_set:  # no line: the rows as they are
        return rows[rows[:, 0] == 0.0, 1:] if rays_only else rows[:, 1:]
    if rays_only:
        keep = rows[:, 0] == 0.0
    else:
        keep = np.ones(len(rows), dtype=bool)
    lines = np.zeros(len(rows), dtype=bool)
    lines[list(matrix.lin_set)] = True
    vectors = rows[:, 1:]
    # Each line (or equality) is also listed with the opposite sign, right after it.
    order = np.repeat(np.arange(len(rows)), np.where(lines, 2, 1))
    signs = np.where(np.diff(np.concatenate([[-1], order])) == 0, -1.0, 1.0)
    chosen = keep[order]
    return (vectors[order] * signs[:, None])[chosen]


def _convert(rows, rep_type, arithmetic: str, what: str,
             row_order: Optional[cdd.RowOrderType] = None):
    """Run cddlib's double description on ``rows``; return the other representation."""
    backend = cdd.gmp if arithmetic == 'exact' else cdd
    try:
        polyhedron = backend.polyhedron_from_matrix(
            backend.matrix_from_array(rows, rep_type=rep_type), row_order=row_order)
        if rep_type == cdd.RepType.GENERATOR:
            return backend.copy_inequalities(polyhedron)
        return backend.copy_generators(polyhedron)
    except RuntimeError as err:
        raise ConeError(f'cddlib ({arithmetic}) failed on {what}: {err}') from err


def compute_integer_generators(generators: np.ndarray, bits: int = EXACT_BITS) -> np.ndarray:
    """
    Scale each generator to unit max-norm and round it to an integer vector.

    Cone membership is invariant to positive scaling of each generator, so only the
    rounding moves the cone, by at most ``2**-bits`` relative per generator.

    Parameters
    ----------
    generators : np.ndarray
        Shape (n, k), columns are generators.
    bits : int
        Resolution of the rounding.

    Returns
    -------
    np.ndarray
        Shape (n, k), integer-valued float array.

    """
    scale = np.max(np.abs(generators), axis=0)
    scale[scale == 0.0] = 1.0
    return np.round(generators / scale * 2.0 ** bits)


def compute_face_from_span(generators: np.ndarray, arithmetic: str = 'float',
                           row_order: Optional[cdd.RowOrderType] = None) -> np.ndarray:
    """
    Compute a face form ``U`` of the cone spanned by the columns of ``generators``.

    Parameters
    ----------
    generators : np.ndarray
        Shape (n, k), columns ``v_j`` spanning ``{sum_j lambda_j v_j, lambda >= 0}``.
        With ``arithmetic='exact'`` they must be integer-valued.
    arithmetic : str
        ``'float'`` or ``'exact'``.
    row_order : cdd.RowOrderType, optional
        Order in which cddlib inserts the generators (default: cddlib's, lexicographic).
        The order changes the intermediate cones, hence the speed and, in floating
        point, whether nearly degenerate inputs come out right.

    Returns
    -------
    np.ndarray
        Shape (m, n), rows ``u`` with ``u @ x <= 0`` for every ``x`` in the cone.

    Raises
    ------
    ConeError
        If cddlib fails (for example "numerical inconsistency" in float arithmetic).

    """
    n, k = generators.shape
    if arithmetic == 'exact':
        rows = [[0] + [int(v) for v in column] for column in generators.T]
    else:
        rows = np.hstack([np.zeros((k, 1)), generators.T])
    inequalities = _convert(rows, cdd.RepType.GENERATOR, arithmetic, f'a {n}x{k} span',
                            row_order)
    # cdd row [0, h] means h @ x >= 0, that is -h @ x <= 0.
    faces = -_rows_to_vectors(inequalities).reshape(-1, n)
    # The row [1, 0, ..., 0] (1 >= 0) may appear for cones; it carries no constraint.
    return faces[np.any(faces != 0.0, axis=1)]


def compute_span_from_face(faces: np.ndarray, arithmetic: str = 'float',
                           row_order: Optional[cdd.RowOrderType] = None) -> np.ndarray:
    """
    Compute generators of the cone ``{x : faces @ x <= 0}``.

    Parameters
    ----------
    faces : np.ndarray
        Shape (m, n).
    arithmetic : str
        ``'float'`` or ``'exact'`` (exact converts each float to its exact rational).
    row_order : cdd.RowOrderType, optional
        Order in which cddlib inserts the rows (default: cddlib's, lexicographic); as
        for :func:`compute_face_from_span`.

    Returns
    -------
    np.ndarray
        Shape (n, k), columns are extreme rays; lines appear as two opposite columns.

    Raises
    ------
    ConeError
        If cddlib fails.

    """
    m, n = faces.shape
    if arithmetic == 'exact':
        rows = [[0] + [Fraction(-float(v)) for v in row] for row in faces]
    else:
        rows = np.hstack([np.zeros((m, 1)), -faces])
    generators = _convert(rows, cdd.RepType.INEQUALITY, arithmetic, f'a {m}x{n} face form',
                          row_order)
    return _rows_to_vectors(generators, rays_only=True).reshape(-1, n).T


def normalize_rows(matrix: np.ndarray) -> np.ndarray:
    """Return ``matrix`` with each row scaled to unit Euclidean norm (zero rows dropped)."""
    norms = np.linalg.norm(matrix, axis=1)
    keep = norms > 0.0
    return matrix[keep] / norms[keep, None]
