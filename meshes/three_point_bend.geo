// Notched beam in three-point bending (paper §4.2; shared/MDEM.md §10).
//
// A beam of length L and depth W (the SENB "width"), x from -L/2 to L/2, y from 0 (bottom,
// the notched face) to W. Mid-span is x = 0. The supports are short segments of length
// l_support on the bottom, centred at x = -S/2 and x = S/2; the load acts on a segment of
// length l_load on the top, centred at x = 0. The notch rises from the bottom at mid-span to
// the depth a0:
//   * notch_width > 0: a straight slot of that width, x in [-notch_width/2, notch_width/2],
//     with a flat end at y = a0 (the machined notch; the default 1 mm is a thin saw cut);
//   * notch_width = 0: a slit, the mesh split along the line x = 0, 0 <= y <= a0 by gmsh's
//     Crack plugin (the mouth node is duplicated too, the tip node stays shared): a true
//     crack for the FEM interaction integral (the paper models its notch that way too).
// Clusters are about h_fine (Frontal-Delaunay: near equilateral) in the band
// |x| <= w_fine/2 above the notch, where the crack runs, and grow to h over `grow` outside it.
// With lattice = 1 (slit only) the region ahead of the notch is instead a structured lattice
// of equilateral triangles of side h_fine (the paper's "equilateral triangular [clusters]
// with sides equal to 1 mm in front of the notch"), one edge family vertical: a parallelogram
// 2 m columns wide (m = round(w_fine / (sqrt(3) h_fine)), each column sqrt(3)/2 h_fine) and
// n = round(lattice_height / h_fine) rows high, its bottom edge rising at 30 degrees through
// the notch tip (the tip is its middle node), meshed transfinite so that every triangle is
// equilateral. A vertical crack then runs up one column of triangles, whose width across the
// crack is the same in every triangle: the crack band's width is exactly the column's.
//
// Parameters (gmsh -setnumber NAME VALUE, or mdemfx.mesh.generate(params=...)), SI units:
//   L, W        beam length and depth [m]                                 (0.276, 0.0999)
//   S           span between the support centres [m]                       (0.254)
//   a0          notch depth from the bottom face [m]                       (0.015)
//   notch_width notch width [m] (0: slit, see above)                       (0.001)
//   l_support   length of each support segment [m]                         (0.005)
//   l_load      length of the loading segment [m]                          (0.005)
//   h           element size away from the notch band [m]                  (W/10)
//   h_fine      element size in the band above the notch [m]                (0.001)
//   w_fine      width of that band [m]                                     (0.02)
//   grow        distance over which the size goes from h_fine to h [m]     (W/4)
//   h_contact   element size at the supports and the load segment [m]      (l_support/3)
//   lattice     1: equilateral lattice ahead of the notch (slit only), 0: not (0)
//   lattice_height  height of that lattice above the notch tip [m]          (0.06)
//   h_notch     element size beside the notch, |x| <= w_fine/2 below the tip [m]  (h_fine)
//
// Physical groups (tags fixed, names are what mdemfx uses):
//   Surface  "beam" (1)
//   Curves   "bottom" (1): the bottom face outside the notch and the supports;
//            "support_left" (2), "support_right" (3): the support segments (bottom face);
//            "load" (4): the loading segment (top face); "top" (5): the rest of the top face;
//            "ends" (6): the two end faces; "notch" (7): the notch faces (slot: its two sides
//            and its end; slit: the original curve, i.e. "notch_minus"); slit only:
//            "notch_minus" (8) and "notch_plus" (9), the two faces ("notch_plus" has the
//            nodes the plugin duplicated; which side gets them is the plugin's choice).
//   Points   "notch_tip" (1) = (0, a0); "load_point" (2) = (0, W) (mid-span, top);
//            "support_left_point" (3) = (-S/2, 0), "support_right_point" (4) = (S/2, 0);
//            slot only: "cmod_left" (5) = (-notch_width/2, 0), "cmod_right" (6) =
//            (notch_width/2, 0): the notch mouth, CMOD = u_x(cmod_right) - u_x(cmod_left);
//            slit only: "notch_mouth" (10) = (0, 0) (one of the two mouth nodes).
If(!Exists(L)) L = 0.276; EndIf
If(!Exists(W)) W = 0.0999; EndIf
If(!Exists(S)) S = 0.254; EndIf
If(!Exists(a0)) a0 = 0.015; EndIf
If(!Exists(notch_width)) notch_width = 0.001; EndIf
If(!Exists(l_support)) l_support = 0.005; EndIf
If(!Exists(l_load)) l_load = 0.005; EndIf
If(!Exists(h)) h = W / 10; EndIf
If(!Exists(h_fine)) h_fine = 0.001; EndIf
If(!Exists(w_fine)) w_fine = 0.02; EndIf
If(!Exists(grow)) grow = W / 4; EndIf
If(!Exists(h_contact)) h_contact = l_support / 3; EndIf
If(!Exists(lattice)) lattice = 0; EndIf
If(!Exists(lattice_height)) lattice_height = 0.06; EndIf
If(!Exists(h_notch)) h_notch = h_fine; EndIf

If(L <= 0 || W <= 0 || S <= 0 || a0 <= 0 || h <= 0 || h_fine <= 0 || w_fine <= 0 || grow <= 0 || h_contact <= 0 || h_notch <= 0)
  Error("three_point_bend.geo: L, W, S, a0, h, h_fine, w_fine, grow, h_contact and h_notch must be > 0");
EndIf
If(S + l_support >= L || a0 >= W || notch_width < 0 || 2 * notch_width >= S - l_support || l_load >= L)
  Error("three_point_bend.geo: need S + l_support < L, a0 < W, 0 <= notch_width < (S - l_support)/2, l_load < L");
EndIf
If(lattice != 0 && lattice != 1)
  Error("three_point_bend.geo: lattice must be 0 or 1");
EndIf
If(lattice == 1)
  If(notch_width > 0)
    Error("three_point_bend.geo: lattice = 1 needs the slit (notch_width = 0)");
  EndIf
  lat_c = h_fine * Sqrt(3) / 2;                        // column width
  lat_m = Floor(w_fine / (2 * lat_c) + 0.5);           // columns either side of the tip
  If(lat_m < 1)
    lat_m = 1;
  EndIf
  lat_n = Floor(lattice_height / h_fine + 0.5);        // rows
  If(lat_n < 1 || a0 - lat_m * h_fine / 2 <= 0 || a0 + lat_m * h_fine / 2 + lat_n * h_fine >= W - 2 * l_load || lat_m * lat_c >= S / 2 - l_support)
    Error("three_point_bend.geo: the lattice (w_fine, lattice_height, h_fine) must fit between the bottom face and the loading segment and inside the span");
  EndIf
EndIf

xs = S / 2;
ls = l_support / 2;
ll = l_load / 2;
wn = notch_width / 2;
// Bottom face, left to right.
Point(1) = {-L / 2, 0, 0, h};
Point(2) = {-xs - ls, 0, 0, h};
Point(3) = {-xs + ls, 0, 0, h};
Point(12) = {-xs, 0, 0, h};
Point(4) = {xs - ls, 0, 0, h};
Point(5) = {xs + ls, 0, 0, h};
Point(13) = {xs, 0, 0, h};
Point(6) = {L / 2, 0, 0, h};
// Top face, right to left.
Point(7) = {L / 2, W, 0, h};
Point(8) = {ll, W, 0, h};
Point(9) = {0, W, 0, h};
Point(10) = {-ll, W, 0, h};
Point(11) = {-L / 2, W, 0, h};
Point(20) = {0, a0, 0, h};      // notch tip

Line(1) = {1, 2};
Line(2) = {2, 12};     // support_left
Line(3) = {12, 3};     // support_left
Line(7) = {4, 13};     // support_right
Line(8) = {13, 5};     // support_right
Line(9) = {5, 6};
Line(10) = {6, 7};     // right end
Line(11) = {7, 8};
Line(12) = {8, 9};     // load
Line(13) = {9, 10};    // load
Line(14) = {10, 11};
Line(15) = {11, 1};    // left end

If(notch_width > 0)
  Point(21) = {-wn, 0, 0, h};     // cmod_left
  Point(22) = {-wn, a0, 0, h};
  Point(23) = {wn, a0, 0, h};
  Point(24) = {wn, 0, 0, h};      // cmod_right
  Line(4) = {3, 21};
  Line(5) = {24, 4};
  Line(20) = {21, 22};   // notch, left side
  Line(21) = {22, 20};   // notch end
  Line(22) = {20, 23};   // notch end
  Line(23) = {23, 24};   // notch, right side
  Curve Loop(1) = {1, 2, 3, 4, 20, 21, 22, 23, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  Plane Surface(1) = {1};
  Physical Curve("bottom", 1) = {1, 4, 5, 9};
  Physical Curve("notch", 7) = {20, 21, 22, 23};
  Physical Point("cmod_left", 5) = {21};
  Physical Point("cmod_right", 6) = {24};
Else
  Point(21) = {0, 0, 0, h};       // notch mouth
  Line(4) = {3, 21};
  Line(5) = {21, 4};
  Line(20) = {21, 20};   // the slit, mouth to tip
  Curve Loop(1) = {1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  If(lattice == 1)
    // The lattice: node (i, j) at P_BL + i (lat_c, h_fine / 2) + j (0, h_fine).
    Point(30) = {-lat_m * lat_c, a0 - lat_m * h_fine / 2, 0, h_fine};
    Point(31) = {lat_m * lat_c, a0 + lat_m * h_fine / 2, 0, h_fine};
    Point(32) = {lat_m * lat_c, a0 + lat_m * h_fine / 2 + lat_n * h_fine, 0, h_fine};
    Point(33) = {-lat_m * lat_c, a0 - lat_m * h_fine / 2 + lat_n * h_fine, 0, h_fine};
    Line(30) = {30, 20};
    Line(31) = {20, 31};
    Line(32) = {31, 32};
    Line(33) = {32, 33};
    Line(34) = {33, 30};
    Curve Loop(2) = {30, 31, 32, 33, 34};
    Plane Surface(2) = {2};
    Transfinite Curve{30, 31} = lat_m + 1;
    Transfinite Curve{32, 34} = lat_n + 1;
    Transfinite Curve{33} = 2 * lat_m + 1;
    Transfinite Surface{2} = {30, 31, 32, 33} Left;
    Plane Surface(1) = {1, 2};
  Else
    Plane Surface(1) = {1};
  EndIf
  Curve{20} In Surface{1};
  Physical Curve("bottom", 1) = {1, 4, 5, 9};
  Physical Curve("notch", 7) = {20};
  Physical Point("notch_mouth", 10) = {21};
EndIf

If(lattice == 1)
  Physical Surface("beam", 1) = {1, 2};
Else
  Physical Surface("beam", 1) = {1};
EndIf
Physical Curve("support_left", 2) = {2, 3};
Physical Curve("support_right", 3) = {7, 8};
Physical Curve("load", 4) = {12, 13};
Physical Curve("top", 5) = {11, 14};
Physical Curve("ends", 6) = {10, 15};
Physical Point("notch_tip", 1) = {20};
Physical Point("load_point", 2) = {9};
Physical Point("support_left_point", 3) = {12};
Physical Point("support_right_point", 4) = {13};

// Size: h_fine in the band above the notch, h_notch beside the notch below its tip,
// h_contact at the supports and the load, h elsewhere (the smallest wins).
Field[1] = Box;
Field[1].VIn = h_fine;
Field[1].VOut = h;
Field[1].XMin = -w_fine / 2;
Field[1].XMax = w_fine / 2;
Field[1].YMin = -W;
Field[1].YMax = 2 * W;
Field[1].Thickness = grow;
Field[2] = Box;
Field[2].VIn = h_contact;
Field[2].VOut = h;
Field[2].XMin = -xs - 2 * ls;
Field[2].XMax = -xs + 2 * ls;
Field[2].YMin = -W;
Field[2].YMax = 2 * ls;
Field[2].Thickness = 4 * l_support;
Field[3] = Box;
Field[3].VIn = h_contact;
Field[3].VOut = h;
Field[3].XMin = xs - 2 * ls;
Field[3].XMax = xs + 2 * ls;
Field[3].YMin = -W;
Field[3].YMax = 2 * ls;
Field[3].Thickness = 4 * l_support;
Field[4] = Box;
Field[4].VIn = h_contact;
Field[4].VOut = h;
Field[4].XMin = -2 * ll;
Field[4].XMax = 2 * ll;
Field[4].YMin = W - 2 * ll;
Field[4].YMax = 2 * W;
Field[4].Thickness = 4 * l_load;
Field[6] = Box;
Field[6].VIn = h_notch;
Field[6].VOut = h;
Field[6].XMin = -w_fine / 2;
Field[6].XMax = w_fine / 2;
Field[6].YMin = -W;
Field[6].YMax = a0;
Field[6].Thickness = grow;
Field[5] = Min;
Field[5].FieldsList = {1, 2, 3, 4, 6};
Background Field = 5;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 6;

If(notch_width == 0)
  // Split the mesh along the slit (see meshes/crack_plate.geo): the new discrete curve
  // (tag 24) carries the duplicated nodes ("notch_plus"); the mouth, a boundary point, is
  // duplicated as well (OpenBoundaryPhysicalGroup), the tip is not.
  Mesh 2;
  Plugin(Crack).Dimension = 1;
  Plugin(Crack).PhysicalGroup = 7;
  Plugin(Crack).NewPhysicalGroup = 9;
  Plugin(Crack).OpenBoundaryPhysicalGroup = 10;
  Plugin(Crack).NormalX = 0;
  Plugin(Crack).NormalY = 0;
  Plugin(Crack).NormalZ = 1;
  Plugin(Crack).Run;
  Physical Curve("notch_plus", 9) = {24};
  Physical Curve("notch_minus", 8) = {20};
  Mesh.MeshOnlyEmpty = 1;
EndIf
