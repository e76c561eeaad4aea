(square_pocket.nc: a 40 x 30 mm pocket with 5 mm corner radii, then a sharp-cornered inner pass)
(written for nctraj; metric, absolute, XY plane)
%
N10 G21 G90 G17 G94
N20 G0 Z10
N30 G0 X25 Y20
N40 G1 Z-1 F300
N50 G1 X55 F1200            ; bottom edge
N60 G3 X60 Y25 I0 J5        ; corner arcs: IJK centre offsets
N70 G1 Y45
N80 G3 X55 Y50 I-5 J0
N90 G1 X25
N100 G3 X20 Y45 I0 J-5
N110 G1 Y25
N120 G3 X25 Y20 I5 J0
N130 G91 G1 X5 Y5           ; step over, incremental
N140 X25
N150 Y20
N160 X-30
N170 Y-20
N180 G90 G0 Z10
N190 M2
%
