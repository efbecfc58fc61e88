// Notched plate with a hole and an inclusion: the FEM-equivalence geometry.
// A W x H plate with an edge notch (length a, width w, from the left edge at mid-height),
// a circular hole (centre (xh, yh), radius r) and a rectangular inclusion region.
// Mesh size h far away, h_tip near the notch tip and the hole. Parameters via -setnumber.
SetFactory("OpenCASCADE");
If(!Exists(W)) W = 2.0; EndIf
If(!Exists(H)) H = 1.0; EndIf
If(!Exists(a)) a = 0.5; EndIf
If(!Exists(w)) w = 0.04; EndIf
If(!Exists(xh)) xh = 1.35; EndIf
If(!Exists(yh)) yh = 0.55; EndIf
If(!Exists(r)) r = 0.18; EndIf
If(!Exists(h)) h = 0.05; EndIf
If(!Exists(h_tip)) h_tip = 0.01; EndIf

Rectangle(1) = {0, 0, 0, W, H};
Rectangle(2) = {-1, H/2 - w/2, 0, 1 + a - w/2, w};
Disk(3) = {a - w/2, H/2, 0, w/2, w/2};
Disk(4) = {xh, yh, 0, r, r};
Rectangle(5) = {0.9, 0.08, 0, 0.9, 0.16};
plate() = BooleanDifference{ Surface{1}; Delete; }{ Surface{2, 3, 4}; Delete; };
all() = BooleanFragments{ Surface{plate()}; Delete; }{ Surface{5}; Delete; };
eps = 1e-6;
inc() = Surface In BoundingBox{0.9 - eps, 0.08 - eps, -eps, 1.8 + eps, 0.24 + eps, eps};
rock() = Surface{:};
rock() -= inc();
Physical Surface("rock") = {rock()};
Physical Surface("inclusion") = {inc()};
Physical Curve("bottom") = Curve In BoundingBox{-eps, -eps, -eps, W + eps, eps, eps};
Physical Curve("top") = Curve In BoundingBox{-eps, H - eps, -eps, W + eps, H + eps, eps};
Physical Curve("right") = Curve In BoundingBox{W - eps, -eps, -eps, W + eps, H + eps, eps};
Physical Curve("left") = Curve In BoundingBox{-eps, -eps, -eps, eps, H + eps, eps};
Physical Curve("hole") = Curve In BoundingBox{xh - r - eps, yh - r - eps, -eps, xh + r + eps, yh + r + eps, eps};
Physical Curve("notch") = Curve In BoundingBox{-eps, H/2 - w/2 - eps, -eps, a + eps, H/2 + w/2 + eps, eps};
Physical Point("corner") = Point In BoundingBox{-eps, -eps, -eps, eps, eps, eps};

Field[1] = Distance;
Field[1].CurvesList = {Curve In BoundingBox{-eps, H/2 - w/2 - eps, -eps, a + eps, H/2 + w/2 + eps, eps}};
Field[1].Sampling = 200;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_tip;
Field[2].SizeMax = h;
Field[2].DistMin = 0.02;
Field[2].DistMax = 0.5;
Field[3] = Distance;
Field[3].CurvesList = {Curve In BoundingBox{xh - r - eps, yh - r - eps, -eps, xh + r + eps, yh + r + eps, eps}};
Field[3].Sampling = 200;
Field[4] = Threshold;
Field[4].InField = 3;
Field[4].SizeMin = 2 * h_tip;
Field[4].SizeMax = h;
Field[4].DistMin = 0.01;
Field[4].DistMax = 0.3;
Field[5] = Min;
Field[5].FieldsList = {2, 4};
Background Field = 5;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 6;
