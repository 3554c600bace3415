# The seed paper's stitched catenary (Zhou, Zhang, Li, J. Zhejiang Univ. Sci. A 12(12), 2011, Table 1),
# 3D: 10 spans of 50 m, stagger +/-300 mm, stitch wires. [P] = given in the paper; [A] = chosen here
# (the paper omits it); the reason or source is beside each [A]. See docs/catenary.md.
name: seed
source: "Zhou, Zhang, Li 2011 (seed paper) Table 1; omitted values documented in docs/catenary.md"
n_spans: 10                   # [P] 500 m, ten spans
span_length_m: 50.0           # [P]
# [A] six droppers per 50 m span (count per Chinese high-speed practice), 5 m end bays, 8 m spacing;
# the third dropper of the 8th span is then at 371 m, matching the paper's "about 370 m".
droppers_m: [5.0, 13.0, 21.0, 29.0, 37.0, 45.0]
contact_wire:                 # CTMH-150
  tension_N: 30000.0          # [P]
  mass_per_length_kg_m: 1.35  # [P]
  bending_stiffness_Nm2: 214.8  # [A] E = 120 GPa (Cu-Mg) x I of a 150 mm^2 round section
  axial_stiffness_N: 1.8e7    # [A] E A = 120 GPa x 150 mm^2
  radius_m: 0.00691           # [A] radius of the 150 mm^2 equivalent round section
messenger_wire:               # JTMH-120
  tension_N: 21000.0          # [P]
  mass_per_length_kg_m: 1.07  # [P]
  bending_stiffness_Nm2: 131.7  # [A] as the EN 50318 messenger of the same mass per length (stranded)
  axial_stiffness_N: 1.32e7   # [A] E A = 110 GPa (bronze) x 120 mm^2
  radius_m: 0.007
stitch_wire:                  # JTMH-35
  length_m: 18.0              # [A] 18 m, the usual stitch length of Re330-type Chinese 350 km/h lines
  wire:
    tension_N: 3500.0         # [P]
    mass_per_length_kg_m: 0.31  # [P]
    bending_stiffness_Nm2: 10.7 # [A] E = 110 GPa x I of a 35 mm^2 round section
    axial_stiffness_N: 3.85e6 # [A] 110 GPa x 35 mm^2
    radius_m: 0.0035
dropper:
  stiffness_N_m: 100000.0     # [A] 1e5 N/m in tension (the Chinese 350 km/h set in seed-case.md)
  mass_per_length_kg_m: 0.14  # [A] same source
  clamp_mass_contact_kg: 0.165    # [A] benchmark-style clamp masses (low confidence, no Chinese source)
  clamp_mass_messenger_kg: 0.195  # [A]
steady_arm:
  vertical_stiffness_N_m: 600.0   # [A] hinged arm: radial force T*4s/L = 720 N over a 1.2 m arm
  mass_kg: 1.0                # [A] about 1 kg lumped at the contact wire
  lateral_stiffness_N_m: 1.0e6  # [A] registration is stiff laterally
messenger_support:
  vertical_stiffness_N_m: null  # [A] rigid cantilever support
stagger_m: 0.3                # [P] zig-zag +/-300 mm
presag_m: 0.0                 # [A] Chinese 350 km/h lines are built without pre-sag
contact_height_m: 5.3         # [A] Chinese high-speed design height
encumbrance_m: 1.6            # [A] 1.6 m, the Chinese 350 km/h value in seed-case.md
damping:
  alpha_1_s: 0.0125           # [A] as the EN 50318 sheet
  beta_s: 1.0e-4              # [A]
mesh:
  element_length_m: 0.25
  lateral: true
  axial: true
