# DSA380 3-mass model (head, upper frame, lower frame), as quoted in ../shared/reference/seed-case.md
# (Wang, Liu et al., IEEE Trans. Power Delivery, Table II). Static uplift 70 N (Chinese practice) plus
# the published aerodynamic law F = 0.00095 v^2 + 0.0017 v - 0.2 N (v in km/h).
name: dsa380
source: "DSA380 3-mass set and aerodynamic law quoted in seed-case.md"
kind: lumped
masses_kg: [7.12, 6.0, 5.8]          # [P]
stiffness_N_m: [9430.0, 14100.0, 0.1]  # [P]
damping_Ns_m: [0.0, 0.0, 70.0]       # [P]
static_uplift_N: 70.0                # [P]
uplift_on: 2                         # the lower frame
aero: {c2_N_per_kmh2: 0.00095, c1_N_per_kmh: 0.0017, c0_N: -0.2}   # [P]
contact_stiffness_N_m: 50000.0       # [A] as EN 50318
