# A Chinese 350 km/h simple catenary: the parameter set quoted in ../shared/reference/seed-case.md
# (stagger, encumbrance, tensions, droppers) beside the DSA380 pantograph. [P] quoted there; [A] chosen.
name: cn350
source: "Chinese 350 km/h catenary quoted with the DSA380 set (Wang, Liu et al., IEEE Trans. Power Delivery)"
n_spans: 10                   # [A]
span_length_m: 50.0           # [A] as the seed catenary
droppers_m: [5.0, 13.0, 21.0, 29.0, 37.0, 45.0]   # [A] as the seed catenary
contact_wire:
  tension_N: 27000.0          # [P]
  mass_per_length_kg_m: 1.35  # [A] CTMH-150 as the seed catenary (not quoted)
  bending_stiffness_Nm2: 214.8  # [A]
  axial_stiffness_N: 1.8e7    # [A]
  radius_m: 0.00691
messenger_wire:
  tension_N: 21000.0          # [P]
  mass_per_length_kg_m: 1.07  # [A] JTMH-120 as the seed catenary
  bending_stiffness_Nm2: 131.7  # [A]
  axial_stiffness_N: 1.32e7   # [A]
  radius_m: 0.007
dropper:
  stiffness_N_m: 100000.0     # [P]
  mass_per_length_kg_m: 0.14  # [P]
  clamp_mass_contact_kg: 0.165    # [A]
  clamp_mass_messenger_kg: 0.195  # [A]
steady_arm:
  vertical_stiffness_N_m: 540.0   # [A] hinged arm: T*4s/L = 648 N over a 1.2 m arm
  mass_kg: 1.0                # [A]
  lateral_stiffness_N_m: 1.0e6
messenger_support:
  vertical_stiffness_N_m: null  # [A] rigid
stagger_m: 0.3                # [P]
presag_m: 0.0                 # [A]
contact_height_m: 5.3         # [A]
encumbrance_m: 1.6            # [P]
damping: {alpha_1_s: 0.0125, beta_s: 1.0e-4}   # [A]
mesh: {element_length_m: 0.25, lateral: true, axial: false}
