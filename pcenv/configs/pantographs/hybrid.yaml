# The seed paper's rigid-flexible ("hybrid") pantograph: two flexible collector strips (the calibrated
# seed strip, configs/strips/seed-strip.yaml, first five frequencies = the paper's Table 2) on their
# suspensions over the DSA380 frame. Everything but the strips is as the `rigid` pantograph.
name: hybrid
source: "Seed paper (rigid-flexible model, Table 2 strip frequencies); DSA380 frame and uplift (seed-case.md)"
kind: hybrid
strip: seed-strip                 # 3.56 kg, suspension 4715 N/m per strip (DSA380 head / 2)
strip_spacing_m: 0.6              # [A] as `rigid`
strip_modes: 12                   # fixed-interface modes kept per strip (Table 2 modes within 0.22 %)
strip_damping_ratio: 0.02         # [A] 2 % modal damping of the strip's own modes
suspension_damping_Ns_m: 0.0      # [P] DSA380 head damping is 0
frame_masses_kg: [6.0, 5.8]       # [P] upper frame, lower frame
frame_stiffness_N_m: [14100.0, 0.1]  # [P]
frame_damping_Ns_m: [0.0, 70.0]   # [P]
static_uplift_N: 70.0             # [P]
uplift_on: 1                      # the lower frame
aero: {c2_N_per_kmh2: 0.00095, c1_N_per_kmh: 0.0017, c0_N: -0.2}   # [P]
contact_stiffness_N_m: 50000.0    # [A] as EN 50318
friction_coefficient: 0.2         # [A] as `rigid`
contact_normal: deformed           # the force along the deformed strip's normal, its turn in the step
                                   # (docs/pantographs.md); the environments pin `undeformed`
contact_width_m: 0.04             # [A] the carbon's width along X (40 x 22 mm, configs/strips/seed-strip.yaml)
contact_width_points: 2           # the penalty spread over that width, two Gauss points per strip (exact in
                                  # full contact; docs/pantographs.md, "The strip's width"); the environments pin 1
