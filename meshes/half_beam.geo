// Half of the notched beam in three-point bending (x >= 0), for the cohesive crack on the
// symmetry line (mdemfx.fem.cohesive: Petersson's influence-matrix method).
//
// The beam of meshes/three_point_bend.geo cut at mid-span: x from 0 to L/2, y from 0 (bottom,
// notched face) to W. The symmetry line x = 0 is split into the notch face (0 <= y <= a0,
// traction free) and the ligament (a0 <= y <= W), on which the cohesive crack runs. The
// ligament carries n_lig + 1 equally spaced nodes (transfinite), spacing (W - a0) / n_lig;
// the element size grows from that spacing at the symmetry line to h over the distance grow.
// The support is the segment of length l_support centred at x = S/2 on the bottom; the load
// the half segment 0 <= x <= l_load/2 on the top.
//
// Parameters (gmsh -setnumber NAME VALUE, or mdemfx.mesh.generate(params=...)), SI units:
//   L, W        beam length and depth [m]                                 (0.276, 0.0999)
//   S           span between the support centres [m]                       (0.254)
//   a0          notch depth from the bottom face [m]                       (0.015)
//   l_support   length of the support segment [m]                          (0.005)
//   l_load      length of the (whole) loading segment [m]                  (0.005)
//   n_lig       number of ligament segments                                (85)
//   h           element size away from the symmetry line [m]               (W/10)
//   grow        distance over which the size goes from the ligament spacing to h [m]  (W/2)
//   h_contact   element size at the support [m]                            (l_support/5)
//
// Physical groups (names are what mdemfx uses):
//   Surface "beam" (1)
//   Curves  "ligament" (1): x = 0, a0 <= y <= W; "notch" (2): x = 0, 0 <= y <= a0;
//           "bottom" (3): the bottom face outside the support; "support" (4); "end" (5):
//           x = L/2; "top" (6): the top face outside the load; "load" (7)
//   Points  "notch_tip" (1) = (0, a0); "load_point" (2) = (0, W); "notch_mouth" (3) = (0, 0);
//           "support_point" (4) = (S/2, 0)
If(!Exists(L)) L = 0.276; EndIf
If(!Exists(W)) W = 0.0999; EndIf
If(!Exists(S)) S = 0.254; EndIf
If(!Exists(a0)) a0 = 0.015; EndIf
If(!Exists(l_support)) l_support = 0.005; EndIf
If(!Exists(l_load)) l_load = 0.005; EndIf
If(!Exists(n_lig)) n_lig = 85; EndIf
If(!Exists(h)) h = W / 10; EndIf
If(!Exists(grow)) grow = W / 2; EndIf
If(!Exists(h_contact)) h_contact = l_support / 5; EndIf

If(L <= 0 || W <= 0 || S <= 0 || a0 <= 0 || h <= 0 || grow <= 0 || h_contact <= 0 || n_lig < 2)
  Error("half_beam.geo: L, W, S, a0, h, grow, h_contact must be > 0 and n_lig >= 2");
EndIf
If(S + l_support >= L || a0 >= W || l_load >= S - l_support || l_support <= 0 || l_load <= 0)
  Error("half_beam.geo: need S + l_support < L, a0 < W, 0 < l_load < S - l_support, l_support > 0");
EndIf

hl = (W - a0) / n_lig;
Point(1) = {0, 0, 0, h};                        // notch mouth
Point(2) = {S / 2 - l_support / 2, 0, 0, h};
Point(3) = {S / 2, 0, 0, h};
Point(4) = {S / 2 + l_support / 2, 0, 0, h};
Point(5) = {L / 2, 0, 0, h};
Point(6) = {L / 2, W, 0, h};
Point(7) = {l_load / 2, W, 0, h};
Point(8) = {0, W, 0, h};                        // load point
Point(9) = {0, a0, 0, h};                       // notch tip

Line(1) = {1, 2};    // bottom
Line(2) = {2, 3};    // support
Line(3) = {3, 4};    // support
Line(4) = {4, 5};    // bottom
Line(5) = {5, 6};    // end
Line(6) = {6, 7};    // top
Line(7) = {7, 8};    // load
Line(8) = {8, 9};    // ligament, top to tip
Line(9) = {9, 1};    // notch face
Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7, 8, 9};
Plane Surface(1) = {1};
Transfinite Curve{8} = n_lig + 1;

Physical Surface("beam", 1) = {1};
Physical Curve("ligament", 1) = {8};
Physical Curve("notch", 2) = {9};
Physical Curve("bottom", 3) = {1, 4};
Physical Curve("support", 4) = {2, 3};
Physical Curve("end", 5) = {5};
Physical Curve("top", 6) = {6};
Physical Curve("load", 7) = {7};
Physical Point("notch_tip", 1) = {9};
Physical Point("load_point", 2) = {8};
Physical Point("notch_mouth", 3) = {1};
Physical Point("support_point", 4) = {3};

// Size: the ligament spacing at the symmetry line, growing linearly to h over grow;
// h_contact at the support; the smallest wins.
Field[1] = Distance;
Field[1].CurvesList = {8, 9};
Field[1].Sampling = 4 * n_lig;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = hl;
Field[2].SizeMax = h;
Field[2].DistMin = 0;
Field[2].DistMax = grow;
Field[3] = Box;
Field[3].VIn = h_contact;
Field[3].VOut = h;
Field[3].XMin = S / 2 - l_support;
Field[3].XMax = S / 2 + l_support;
Field[3].YMin = -W;
Field[3].YMax = l_support;
Field[3].Thickness = 4 * l_support;
Field[4] = Min;
Field[4].FieldsList = {2, 3};
Background Field = 4;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 6;
