# Seed paper, Fig. 7 (and Figs. 5, 6, 8, Table 3 from its 350 km/h cases): contact loss against speed for
# the rigid-flexible (hybrid) and the rigid pantograph models on the seed line, 250 to 400 km/h.
# A study, not a scenario: `pcenv reproduce` expands it into one case per base and speed (docs/cli.md).
study: sweep
title: "Contact loss against speed (Fig. 7); 350 km/h cases for Figs. 5, 6, 8 and Table 3"
bases: [seed-350-hybrid, seed-350-rigid]
speeds_kmh: [250, 275, 300, 325, 350, 375, 400]
# --quick: leaves out 250 and 275 km/h, the longest runs (no loss of contact at 300 km/h or below on quick runs)
quick_speeds_kmh: [300, 325, 350, 375, 400]
set: {}
