"""Cohesive reference of the disc at coarse ligament spacings (4, 3, 2 mm) (diag, session 4)."""
import sys; sys.path.insert(0, "workflows")
import brazilian as bz
for H in (40e6, 100e6):
    for n in (13, 17, 26, 104):
        r = bz.cohesive_reference(H, n_lig=n)
        print(f"H={H/1e6:g} MPa n_lig={n} spacing={r['spacing']*1e3:.2f} mm P_max={r['P_max']/1e3:.3f} kN", flush=True)
