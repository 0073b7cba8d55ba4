"""The seam-measurement variants: which formula turns a seam's pixels into base points.

One registry for every study that measures a seam with a hand camera and a known height (the
eye-in-hand study, the hand-eye study and its error budget):

- ``printed``: :func:`eyebench.paper.backproject` with eqs. (2-2)-(2-4) as printed;
- ``corrected``: the ray from the lens (the geometrically correct form);
- ``corrected_psi0``: the corrected ray with the psi = 0 matrix of eq. (2-1);
- ``printed_psi0``: the paper's complete recipe, printed formula and psi = 0 (error budget);
- ``opencv``: :func:`eyebench.baselines.backproject_opencv` (undistortion, ray from the pose).

:data:`SWEPT` are the variants the sweeps of both studies measure, in table order.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["SWEPT", "VARIANTS", "SeamVariant"]


@dataclass(frozen=True)
class SeamVariant:
    """One way of measuring a seam.

    Attributes
    ----------
    name : str
        The variant's name in the tidy tables.
    formula : str
        ``"printed"`` or ``"corrected"`` (the ``variant`` of :func:`eyebench.paper.backproject`)
        or ``"opencv"`` (the OpenCV route).
    psi_zero : bool
        Whether the camera matrix drops the roll psi (eq. 2-1).
    """

    name: str
    formula: str
    psi_zero: bool = False

    @property
    def paper_kwargs(self) -> dict:
        """Keywords of :func:`eyebench.paper.backproject` (not for ``opencv``)."""
        if self.formula == "opencv":
            raise ValueError("variant 'opencv' is not one of the paper's formulas")
        return {"variant": self.formula, **({"psi_zero": True} if self.psi_zero else {})}


VARIANTS: dict[str, SeamVariant] = {
    v.name: v
    for v in (
        SeamVariant("printed", "printed"),
        SeamVariant("corrected", "corrected"),
        SeamVariant("corrected_psi0", "corrected", psi_zero=True),
        SeamVariant("printed_psi0", "printed", psi_zero=True),
        SeamVariant("opencv", "opencv"),
    )
}
#: The variants measured by the sweeps of the eye-in-hand and hand-eye studies.
SWEPT = ("printed", "corrected", "corrected_psi0", "opencv")
