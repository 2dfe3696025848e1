"""Load-time rank check of the permanent constraint rows (seed 000 §3.1: "the possible
over-constrained elements of the transmission system can be detected").

A row that is a linear combination of earlier rows adds no kinematic information: solving
through it would hide a modelling error (two gear paths that fight each other, a speed source
on a shaft that is already fixed). We report every such row with the elements it repeats.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Redundancy:
    """Row ``element`` is implied by the rows of ``implied_by``."""

    element: str
    implied_by: tuple[str, ...]

    def describe(self) -> str:
        others = ", ".join(f"'{e}'" for e in self.implied_by)
        return (f"over-constrained: element '{self.element}' repeats a constraint already "
                f"imposed by {others}; remove one of them or free a shaft")


def find_redundant_rows(rows: np.ndarray, names: list[str], tol: float = 1e-9
                        ) -> list[Redundancy]:
    """Scan rows in order; return each row that lies in the span of the independent ones.

    A matrix of full row rank at the tolerance of all its rows has none, which one rank
    settles: a subset of its rows has a smallest singular value no smaller than the whole's
    (interlacing), and the scan's tolerance for it is no larger."""
    if rows.shape[0] and np.linalg.matrix_rank(
            rows, tol=tol * max(1.0, float(np.abs(rows).max()))) == rows.shape[0]:
        return []
    found: list[Redundancy] = []
    basis: list[int] = []
    for i in range(rows.shape[0]):
        candidate = rows[[*basis, i]]
        scale = max(1.0, float(np.abs(candidate).max()))
        if np.linalg.matrix_rank(candidate, tol=tol * scale) > len(basis):
            basis.append(i)
            continue
        if basis:
            coeffs, *_ = np.linalg.lstsq(rows[basis].T, rows[i], rcond=None)
            implied = tuple(dict.fromkeys(
                names[b] for b, c in zip(basis, coeffs, strict=True) if abs(c) > tol
            ))
        else:
            implied = ()
        found.append(Redundancy(names[i], implied or (names[i],)))
    return found
