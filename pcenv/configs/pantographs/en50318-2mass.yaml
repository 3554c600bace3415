# EN 50318:2002 reference pantograph (2 masses, vertical), per ../shared/reference/en50318.md
name: en50318-2mass
source: "EN 50318:2002 reference pantograph as reconstructed in en50318.md"
kind: lumped
masses_kg: [7.2, 15.0]          # [P] head m1, frame m2
stiffness_N_m: [4200.0, 50.0]   # [P] k1 head-frame, k2 frame-car body
damping_Ns_m: [10.0, 90.0]      # [P] c1, c2
static_uplift_N: 120.0          # [A] on the frame
uplift_on: 1                    # the frame
contact_stiffness_N_m: 50000.0  # [P]
aero: {c2_N_per_kmh2: 0.0, c1_N_per_kmh: 0.0, c0_N: 0.0}   # [A] no aerodynamic force
