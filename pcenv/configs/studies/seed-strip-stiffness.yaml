# Seed paper, Fig. 8 and Table 2: is the 110-120 Hz component of the hybrid model's vertical strip
# acceleration the strip's second mode? Rerun the 350 km/h hybrid case with the strip's elastic moduli
# (E and G of the central section and the horns) scaled by 0.8: every strip frequency then falls by
# about sqrt(0.8) = 0.894 (the soft mount springs shift it slightly less), and a peak that belongs to the
# strip must follow. The `nominal` variant is the sweep's 350 km/h hybrid case (run once, shared).
study: strip-stiffness
title: "Strip stiffness x 0.8: does the acceleration peak follow the strip's second mode? (Fig. 8, Table 2)"
bases: [seed-350-hybrid]
speeds_kmh: [350]
variants:
  nominal: {}
  soft:
    scale:
      pantograph.strip.central.material.E_Pa: 0.8
      pantograph.strip.central.material.G_Pa: 0.8
      pantograph.strip.horn.material.E_Pa: 0.8
      pantograph.strip.horn.material.G_Pa: 0.8
