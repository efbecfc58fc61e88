"""Opening-based traction-free crack of tracked beams at unloading, quick (diag, session 4):
lattice 3 and 6 mm, unstructured 3 and 6 mm."""
import json, sys
sys.path.insert(0, "workflows")
import three_point_bend as tpb
out = sys.argv[1]
s = tpb.run(out, quick=True, failure=True, progress=False, tracking=True, compare=False,
            sizes=[3e-3, 6e-3], unstructured_sizes=[3e-3, 6e-3])
for k, r in s["runs"].items():
    a = r.get("at_unload") or {}
    print(k, "peak", r.get("peak_force"), "tf", a.get("traction_free_length"), "open", a.get("opening_free"), "crack", a.get("crack_length"))
for k, u in s["objectivity"]["unstructured"].items():
    print("unstr", k, {q: u.get(q) for q in ("peak_force", "traction_free_length", "opening_free_length", "opening_free_length_diff_vs_reference", "traction_free_length_diff_vs_reference", "crack_length")})
