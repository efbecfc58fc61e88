"""Materials: 2D elasticity matrices and their validation.

Voigt order ``(xx, yy, xy)`` with engineering shear ``γ_xy = 2 ε_xy`` (shared/MDEM.md §1), so that
``σ = C ε`` (Eq. 5) with a symmetric positive-definite 3×3 ``C``. Units: Pa, kg/m³.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError

__all__ = ["Material", "InputError", "elasticity_matrix"]


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise InputError(f"{name} must be a positive finite number, got {value!r}")
    return v


def elasticity_matrix(E: float, nu: float, plane: str = "strain") -> np.ndarray:
    """Isotropic 2D elasticity matrix.

    Args:
        E: Young's modulus [Pa], > 0.
        nu: Poisson's ratio, in (-1, 0.5).
        plane: ``"strain"`` (default) or ``"stress"``.

    Returns:
        (3, 3) ``C`` in Voigt order with engineering shear (Eq. 5).
    """
    E = _positive("Young's modulus E", E)
    nu = float(nu)
    if not (-1.0 < nu < 0.5):
        raise InputError(f"Poisson's ratio nu must lie in (-1, 0.5), got {nu!r}")
    G = E / (2.0 * (1.0 + nu))
    if plane == "strain":
        lam = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    elif plane == "stress":
        lam = E * nu / (1.0 - nu * nu)  # the plane-stress λ* = 2Gλ/(λ+2G)
    else:
        raise InputError(f"plane must be 'strain' or 'stress', got {plane!r}")
    return np.array([[lam + 2 * G, lam, 0.0], [lam, lam + 2 * G, 0.0], [0.0, 0.0, G]])


@dataclass(frozen=True)
class Material:
    """Elastic material of a region.

    Attributes:
        C: (3, 3) elasticity matrix [Pa], symmetric positive definite (Eq. 5).
        density: mass density ρ [kg/m³], > 0.
        biot: Biot coefficient α of the effective stress ``σ = σ' − α p I``.
        name: a label for messages and outputs.
    """
    C: np.ndarray
    density: float = 2500.0
    biot: float = 1.0
    name: str = "material"

    def __post_init__(self) -> None:
        C = np.array(self.C, dtype=float)
        if C.shape != (3, 3) or not np.all(np.isfinite(C)):
            raise InputError(f"{self.name}: C must be a finite 3x3 matrix, got shape {C.shape}")
        scale = np.abs(C).max()
        if scale == 0 or np.abs(C - C.T).max() > 1e-12 * scale:
            raise InputError(f"{self.name}: C must be symmetric and non-zero")
        C = 0.5 * (C + C.T)
        if np.linalg.eigvalsh(C).min() <= 1e-12 * scale:
            raise InputError(f"{self.name}: C must be positive definite (eigenvalues "
                             f"{np.linalg.eigvalsh(C)})")
        object.__setattr__(self, "C", C)
        object.__setattr__(self, "density", _positive(f"{self.name}: density", self.density))
        b = float(self.biot)
        if not (0.0 <= b <= 1.0):
            raise InputError(f"{self.name}: Biot coefficient must lie in [0, 1], got {b!r}")
        object.__setattr__(self, "biot", b)

    @classmethod
    def isotropic(cls, E: float, nu: float, density: float = 2500.0, plane: str = "strain",
                  biot: float = 1.0, name: str = "material") -> "Material":
        """Isotropic material from Young's modulus E [Pa] and Poisson's ratio nu."""
        return cls(elasticity_matrix(E, nu, plane), density=density, biot=biot, name=name)

    @classmethod
    def orthotropic(cls, E1: float, E2: float, nu12: float, G12: float, angle_deg: float = 0.0,
                    density: float = 2500.0, biot: float = 1.0, name: str = "material"
                    ) -> "Material":
        """Plane-stress orthotropic material, axis 1 rotated ``angle_deg`` from x.

        ``nu12`` is the strain ratio -ε2/ε1 under stress along 1; ``nu21 = nu12 E2/E1``.
        """
        E1, E2, G12 = (_positive(n, v) for n, v in (("E1", E1), ("E2", E2), ("G12", G12)))
        nu21 = nu12 * E2 / E1
        if nu12 * nu21 >= 1:
            raise InputError(f"{name}: nu12*nu21 must be < 1, got {nu12 * nu21}")
        d = 1 - nu12 * nu21
        C = np.array([[E1 / d, nu21 * E1 / d, 0], [nu21 * E1 / d, E2 / d, 0], [0, 0, G12]])
        a = np.radians(angle_deg)
        c, s = np.cos(a), np.sin(a)
        # Strain transformation (engineering shear) from the material to the xy frame.
        T = np.array([[c * c, s * s, -c * s], [s * s, c * c, c * s], [2 * c * s, -2 * c * s, c * c - s * s]])
        Tinv = np.linalg.inv(T)
        return cls(Tinv.T @ C @ Tinv, density=density, biot=biot, name=name)
