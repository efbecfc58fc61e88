"""Fracture mechanics of pre-existing cracks (shared/MDEM.md §7–§9)."""
from .contact_sif import (Tip, TipSIF, crack_tips, face_traction, ligament_forces,
                          sif_from_forces)
from .criteria import (MixedModeResult, K_IIe, K_Ie, cubic_coefficients, evaluate,
                       from_compression_positive, mode_I_growth, mode_II_growth, opening_K_I,
                       sigma_rr, sigma_thetatheta, tau_rtheta, theta_IC, theta_IIC,
                       theta_IIC_roots, to_compression_positive)

__all__ = ["Tip", "TipSIF", "crack_tips", "face_traction", "ligament_forces", "sif_from_forces",
           "MixedModeResult", "evaluate", "theta_IC", "K_Ie", "mode_I_growth", "theta_IIC",
           "theta_IIC_roots", "cubic_coefficients", "K_IIe", "mode_II_growth", "opening_K_I",
           "sigma_rr", "sigma_thetatheta", "tau_rtheta", "to_compression_positive",
           "from_compression_positive"]
