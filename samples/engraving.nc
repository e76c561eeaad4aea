(engraving.nc: the letters NC engraved 0.01 inch deep)
(written for nctraj; INCH units, line numbers, modal motion, a major arc by negative R)
N1 G20 G90 G17
N2 G0 Z0.2
N3 X0.5 Y0.5
N4 G1 Z-0.01 F10
N5 Y1.5 F40                 ; modal G1: N
N6 X1.2 Y0.5
N7 Y1.5
N8 G0 Z0.2
N9 X2.5536 Y1.3536
N10 G1 Z-0.01 F10
N11 G3 X2.5536 Y0.6464 R-0.5 F30   ; C: 270 degrees counter-clockwise
N12 G0 Z0.2
N13 X0 Y0
N14 M30
