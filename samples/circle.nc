(circle.nc: a full circle, a helical ramp down, and an R-format half circle)
(written for nctraj; metric, absolute)
G21 G90 G17
G0 Z5
G0 X60 Y60
G1 Z0 F200
G2 X60 Y60 I-20 J0 F900     (full circle, clockwise, radius 20 mm about X40 Y60)
G2 X60 Y60 Z-1.5 I-20 J0    (one helical turn down 1.5 mm)
G2 X20 Y60 R20              (half circle by radius)
G0 Z5
G0 X60 Y60
M2
