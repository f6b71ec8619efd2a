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
Sparse parameter matrices of dense blocks, the way the problem passes its numbers to CasADi.

Face matrices, span maps and surface maps enter the problem as parameters, so one
``nlpsol`` serves every sequence of the same shape. Each is a sparse MX whose nonzeros are
one parameter symbol, laid out block by block, each block column-major.
"""

from typing import Optional

import casadi as ca
import numpy as np


def compute_blocks_parameter(name: str, block_rows: np.ndarray, num_row_blocks: int, rows,
                             cols: int, block_cols: Optional[np.ndarray] = None,
                             num_col_blocks: Optional[int] = None):
    """
    Return a sparse MX of dense blocks and the symbol of its nonzeros.

    Block ``b`` (``rows[b] x cols``, or ``rows x cols`` for an int) sits in block row
    ``block_rows[b]`` and block column ``block_cols[b]`` (default ``b``; increasing); block
    rows are stacked in order. In CasADi's column-major nonzero order every column belongs
    to one block, so the nonzeros are block by block, each block column-major
    (``np.ravel(order='F')``).
    """
    block_rows = np.asarray(block_rows, dtype=int)
    block_cols = np.arange(len(block_rows)) if block_cols is None \
        else np.asarray(block_cols, dtype=int)
    num_col_blocks = len(block_rows) if num_col_blocks is None else num_col_blocks
    heights = np.broadcast_to(np.asarray(rows), (num_row_blocks,)).astype(int)
    starts = np.concatenate([[0], np.cumsum(heights)])
    # Every block column-major: for block b, column c of cols, rows 0..h_b - 1.
    block_heights = heights[block_rows]
    per_column = np.repeat(block_heights, cols)  # (sum_b cols,) heights
    first_row = np.repeat(starts[block_rows], cols)
    column = (block_cols[:, None] * cols + np.arange(cols)).ravel()
    offsets = np.concatenate([[0], np.cumsum(per_column)])[:-1]
    within = np.arange(int(per_column.sum())) - np.repeat(offsets, per_column)
    row_index = np.repeat(first_row, per_column) + within
    # Compressed columns directly: the nonzeros above are already in CasADi's order.
    column_heights = np.zeros(num_col_blocks * cols, dtype=int)
    column_heights[column] = per_column
    column_starts = np.concatenate([[0], np.cumsum(column_heights)])
    sparsity = ca.Sparsity(int(starts[-1]), num_col_blocks * cols, column_starts.tolist(),
                           row_index.tolist())
    values = ca.MX.sym(name, sparsity.nnz())
    return ca.MX(sparsity, values), values


def compute_block_diagonal_parameter(name: str, blocks: int, rows, cols: int):
    """Return a block-diagonal MX of dense ``rows x cols`` blocks (rows: int or per block)."""
    return compute_blocks_parameter(name, np.arange(blocks), blocks, rows, cols)
