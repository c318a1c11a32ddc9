"""Neighbour search: uniform grid with cell-sorted particles, CSR lists and Verlet skin.

- :func:`find_pairs` ``(x, radius) -> (i, j)``: every pair ``i < j`` within ``radius``.
- :func:`neighbor_lists` ``(x, radius, half=False) -> (start, index)``: CSR lists.
- :class:`VerletList` ``(radius, skin)``: lists rebuilt only when a particle moved > skin / 2.
- :func:`cell_order` ``(x, cell_size) -> order``: cell-sort permutation for ``State.permute``.
"""

from chipsim.neighbors.grid import cell_order, find_pairs, neighbor_lists
from chipsim.neighbors.verlet import VerletList

__all__ = ["find_pairs", "neighbor_lists", "VerletList", "cell_order"]
