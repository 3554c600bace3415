# The seed paper's "rigid model": a rigid multibody pan-head with two rigid collector strips on their
# suspensions, over the DSA380 frame. The DSA380 3-mass set (seed-case.md) fixes the total head mass
# (7.12 kg, split equally over the two strips), the head suspension (9430 N/m, split equally) and the
# frame chain; the geometry of the pan-head is not published there and is assumed [A].
name: rigid
source: "DSA380 3-mass set (seed-case.md) distributed over a two-strip pan-head; geometry assumed"
kind: rigid
strip_mass_kg: 3.56               # [P] 7.12 kg head / 2 strips
strip_roll_inertia_kg_m2: 0.923   # [A] as the seed strip (configs/strips/seed-strip.yaml): horns included
strip_spacing_m: 0.6              # [A] typical 0.5-0.6 m between strips of a 1950 mm pan-head
suspension_stiffness_N_m: 4715.0  # [P] 9430 N/m / 2 strips
suspension_damping_Ns_m: 0.0      # [P] DSA380 head damping is 0
suspension_half_track_m: 0.3      # [A] springs at +/-0.3 m under each strip
longitudinal_stiffness_N_m: 20000.0  # [A] guidance along X, as the seed strip's mounts (configs/strips/seed-strip.yaml)
lateral_stiffness_N_m: 20000.0       # [A] guidance along Z, likewise: X and Z sway at 11.9 Hz
frame_masses_kg: [6.0, 5.8]       # [P] upper frame, lower frame
frame_stiffness_N_m: [14100.0, 0.1]  # [P]
frame_damping_Ns_m: [0.0, 70.0]   # [P]
static_uplift_N: 70.0             # [P] Chinese practice
uplift_on: 1                      # the lower frame
aero: {c2_N_per_kmh2: 0.00095, c1_N_per_kmh: 0.0017, c0_N: -0.2}   # [P] published law
contact_stiffness_N_m: 50000.0    # [A] as EN 50318
friction_coefficient: 0.2         # [A] dry sliding of a carbon strip on a copper wire (0.2-0.3 is usual)
contact_normal: deformed           # the force along the deformed strip's normal, its turn in the step
                                   # (docs/pantographs.md); the environments pin `undeformed`
