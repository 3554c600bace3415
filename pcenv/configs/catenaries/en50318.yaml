# EN 50318:2002 reference catenary, exactly as ../shared/reference/en50318.md
# ([P] published, [A] assumed on that sheet). Planar case: stagger 0, no lateral DOFs.
name: en50318
source: "EN 50318:2002 reference case as reconstructed in the project's reference sheet en50318.md"
n_spans: 10                # [P] 10 x 60 m
span_length_m: 60.0        # [P]
droppers_m: [5.0, 10.5, 17.0, 23.5, 30.0, 36.5, 43.0, 49.5, 55.0]   # [P]
contact_wire:
  tension_N: 20000.0             # [P]
  mass_per_length_kg_m: 1.35     # [P]
  bending_stiffness_Nm2: 195.0   # [P]
messenger_wire:
  tension_N: 16000.0             # [P]
  mass_per_length_kg_m: 1.07     # [P]
  bending_stiffness_Nm2: 131.7   # [P]
dropper:
  stiffness_N_m: 100000.0        # [P] in tension; 0 in compression (slack)
  mass_per_length_kg_m: 0.0      # [P] massless
messenger_support:
  vertical_stiffness_N_m: 50000.0  # [P]
steady_arm:
  vertical_stiffness_N_m: 300.0  # [P]
  mass_kg: 0.0                   # [P] massless
stagger_m: 0.0                   # [P] planar case
presag_m: 0.0                    # [A]
contact_height_m: 5.3            # not used by the dynamics of the linear model
encumbrance_m: 1.2               # only sets dropper lengths (no dynamic effect in the planar case)
damping:
  alpha_1_s: 0.0125              # [A] Rayleigh (PantoCat-benchmark practice)
  beta_s: 1.0e-4                 # [A]
mesh:
  element_length_m: 0.25         # convergence study: docs/catenary.md
  lateral: false
  axial: false
