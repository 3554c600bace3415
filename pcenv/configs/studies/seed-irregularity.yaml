# Seed paper, Figs. 13 and 14: a 20 mm height error of the contact wire at the 3rd dropper of the 8th span
# (0-based span 7, dropper 2: 7 x 50 m + 21 m = 371 m on the seed line, the paper's "about 370 m"),
# both pantograph models at 350 km/h. The defect lies inside the evaluation section [100, 400] m.
study: irregularity
title: "20 mm contact-wire height error at about 370 m (Figs. 13, 14)"
bases: [seed-350-hybrid, seed-350-rigid]
speeds_kmh: [350]
set:
  irregularity:
    defects: [{span: 7, dropper: 2, height_error_m: 0.02}]
