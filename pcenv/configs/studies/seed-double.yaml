# Seed paper, Fig. 16: two pantographs 200 m apart at 350 km/h, both models.
# Both pantographs are judged on the same stretch, section_m = [300, 600] m (six spans, as long as the
# single-pantograph section [100, 400] m): the leading one starts at 225 m (the trailing one then at
# 25 m, where the single runs start) and the run ends when the trailing one leaves the section (the
# leading one at 800 m). The paper's 500 m line is too short for that, so the seed line is lengthened
# to 17 spans (850 m, the leading pantograph stops 50 m before the anchored end); everything else is
# the seed line. The leading pantograph has a 75 m run-in before the section, as in the single runs.
study: double
title: "Two pantographs 200 m apart (Fig. 16)"
bases: [seed-350-hybrid, seed-350-rigid]
speeds_kmh: [350]
set:
  catenary.n_spans: 17
  pantograph_offsets_m: [0.0, 200.0]
  start_m: 225.0
  end_m: 800.0
  section_m: [300.0, 600.0]
