// Plate with one (optionally two) straight through cracks: the SIF geometry (MDEM.md §6, §7, §9).
//
// A W x H rectangle, lower-left corner at (0, 0). Crack 1: length 2a, centre (xc, yc), inclined
// beta degrees from the x axis, from "tip_a" = centre - a e to "tip_b" = centre + a e, with
// e = (cos beta, sin beta). Crack 2 (off while a2 = 0): the same with a2, beta2, xc2, yc2.
// Each crack is a curve embedded in the surface (Curve{..} In Surface{..}), so the mesh has
// nodes and edges along it.
//
// slit = 1: the mesh is split along each crack by gmsh's Crack plugin: the crack nodes are
// duplicated except the two tips (which stay shared), so the two faces are free, unconnected
// boundaries (a true slit, for the FEM SIF). slit = 0: a plain embedded curve (the MDEM band
// representation works on that mesh).
//
// Parameters (gmsh -setnumber NAME VALUE, or mdemfx.mesh.generate(params=...)), SI units:
//   W, H        plate width and height [m]                            (10, 10)
//   a, beta     half length [m], inclination [deg] of crack 1         (0.5, 0)
//   xc, yc      centre of crack 1 [m]                                 (W/2, H/2)
//   a2, beta2   half length [m] (0: no second crack), inclination [deg] of crack 2 (0, 0)
//   xc2, yc2    centre of crack 2 [m]                                 (W/2, H/2 + 2.2 a)
//   h           element size far from the tips [m]                   (W/20)
//   h_tip       element size at the tips [m]                          (a/20)
//   r_tip       radius around each tip meshed uniformly at h_tip [m]  (10 h_tip)
//   grow        growth of the size per unit distance beyond r_tip     (0.1; the K of the
//               interaction integral needs a fine enough mesh along the whole crack, not only
//               at the tips: 0.25 costs about 0.5 %, 0.1 about 0.1 % for a central crack)
//   slit        1: split the mesh along the cracks, 0: embedded curves (1)
//
// Physical groups (tags fixed, names are what mdemfx uses):
//   Surface  "domain" (1)
//   Curves   "bottom" (1), "right" (2), "top" (3), "left" (4)
//            "crack" (10): crack 1, both faces when slit = 1
//            "crack_minus" (12), "crack_plus" (11): its faces (slit = 1 only). "crack_plus" is on
//              the side of n = (-sin beta, cos beta) = z x e (left of e, the tip_a -> tip_b
//              direction): the plugin gives the elements on that side the new, duplicated nodes
//              and stores them in a new discrete curve; "crack_minus" is the original curve.
//            "crack2" (20), "crack2_minus" (22), "crack2_plus" (21): the same for crack 2.
//   Points   "tip_a" (1), "tip_b" (2), "tip2_a" (3), "tip2_b" (4), "corner" (5) = (0, 0),
//            "corner_br" (6) = (W, 0).
// The cracks must lie inside the plate and must not touch each other.
If(!Exists(W)) W = 10.0; EndIf
If(!Exists(H)) H = 10.0; EndIf
If(!Exists(a)) a = 0.5; EndIf
If(!Exists(beta)) beta = 0.0; EndIf
If(!Exists(xc)) xc = W / 2; EndIf
If(!Exists(yc)) yc = H / 2; EndIf
If(!Exists(a2)) a2 = 0.0; EndIf
If(!Exists(beta2)) beta2 = 0.0; EndIf
If(!Exists(xc2)) xc2 = W / 2; EndIf
If(!Exists(yc2)) yc2 = H / 2 + 2.2 * a; EndIf
If(!Exists(h)) h = W / 20; EndIf
If(!Exists(h_tip)) h_tip = a / 20; EndIf
If(!Exists(r_tip)) r_tip = 10 * h_tip; EndIf
If(!Exists(grow)) grow = 0.1; EndIf
If(!Exists(slit)) slit = 1; EndIf

If(a <= 0 || h <= 0 || h_tip <= 0 || grow <= 0)
  Error("crack_plate.geo: a, h, h_tip and grow must be > 0");
EndIf

// Plate: points 1-4, curves 1-4, surface 1.
Point(1) = {0, 0, 0, h};
Point(2) = {W, 0, 0, h};
Point(3) = {W, H, 0, h};
Point(4) = {0, H, 0, h};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

// Crack 1: points 5 (tip_a), 6 (tip_b), curve 5 from tip_a to tip_b.
b1 = beta * Pi / 180;
Point(5) = {xc - a * Cos(b1), yc - a * Sin(b1), 0, h_tip};
Point(6) = {xc + a * Cos(b1), yc + a * Sin(b1), 0, h_tip};
Line(5) = {5, 6};
Curve{5} In Surface{1};
tips() = {5, 6};
ncurves = 5;

// Crack 2 (optional): points 7 (tip2_a), 8 (tip2_b), curve 6.
If(a2 > 0)
  b2 = beta2 * Pi / 180;
  Point(7) = {xc2 - a2 * Cos(b2), yc2 - a2 * Sin(b2), 0, h_tip};
  Point(8) = {xc2 + a2 * Cos(b2), yc2 + a2 * Sin(b2), 0, h_tip};
  Line(6) = {7, 8};
  Curve{6} In Surface{1};
  tips() += {7, 8};
  ncurves = 6;
EndIf

Physical Surface("domain", 1) = {1};
Physical Curve("bottom", 1) = {1};
Physical Curve("right", 2) = {2};
Physical Curve("top", 3) = {3};
Physical Curve("left", 4) = {4};
Physical Curve("crack", 10) = {5};
Physical Point("tip_a", 1) = {5};
Physical Point("tip_b", 2) = {6};
If(a2 > 0)
  Physical Curve("crack2", 20) = {6};
  Physical Point("tip2_a", 3) = {7};
  Physical Point("tip2_b", 4) = {8};
EndIf
Physical Point("corner", 5) = {1};
Physical Point("corner_br", 6) = {2};

// Size: h_tip within r_tip of a tip, then growing linearly (grow per metre) up to h.
Field[1] = Distance;
Field[1].PointsList = {tips()};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_tip;
Field[2].SizeMax = h;
Field[2].DistMin = r_tip;
Field[2].DistMax = r_tip + (h - h_tip) / grow;
Background Field = 2;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 5;

If(slit)
  // The plugin works on a mesh: mesh here, split, and keep the split mesh (MeshOnlyEmpty makes
  // a later generate(2), as in mdemfx.mesh.generate, leave the meshed entities as they are).
  Mesh 2;
  // Crack 1: the new discrete curve (tag ncurves + 1) carries the duplicated nodes ("crack_plus").
  Plugin(Crack).Dimension = 1;
  Plugin(Crack).PhysicalGroup = 10;
  Plugin(Crack).NewPhysicalGroup = 11;
  Plugin(Crack).OpenBoundaryPhysicalGroup = 0;
  Plugin(Crack).NormalX = 0;
  Plugin(Crack).NormalY = 0;
  Plugin(Crack).NormalZ = 1;
  Plugin(Crack).Run;
  Physical Curve("crack_plus", 11) = {ncurves + 1};
  Physical Curve("crack_minus", 12) = {5};
  Physical Curve("crack", 10) += {ncurves + 1};
  If(a2 > 0)
    Plugin(Crack).PhysicalGroup = 20;
    Plugin(Crack).NewPhysicalGroup = 21;
    Plugin(Crack).Run;
    Physical Curve("crack2_plus", 21) = {ncurves + 2};
    Physical Curve("crack2_minus", 22) = {6};
    Physical Curve("crack2", 20) += {ncurves + 2};
  EndIf
  Mesh.MeshOnlyEmpty = 1;
EndIf
