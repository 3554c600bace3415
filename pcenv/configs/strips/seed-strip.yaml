# One collector strip of the seed paper's rigid-flexible pantograph (Zhou, Zhang, Li 2011, section 2.2,
# Table 2), as a 3D beam along Z (pcenv.pantograph.strip; model, mode map and calibration in docs/strip.md).
# [P] published / taken from the project's published sets, [A] assumed, [C] calibrated to Table 2
# (python -m pcenv.pantograph.strip_calibration reproduces the [C] values from the start estimates
# in pcenv/pantograph/strip_calibration.py: START_VALUES).
name: seed-strip
source: "Seed paper Table 2 (60.57, 111.68, 141.90, 150.07, 240.59 Hz) fitted by section properties; DSA380 head mass and stiffness split over two strips; EN 50367 1950 mm pan-head width"

geometry:
  total_length_m: 1.95        # [P] EN 50367 1950 mm pan-head profile, horn tip to horn tip
  flat_length_m: 1.45         # [A] carbon strip / flat working length (as the rigid model's roll inertia)
  top_height_m: 0.04          # [A] contact surface above the carrier's shear centre (22 mm carbon on the carrier)
  horn_drop_m: 0.12           # [A] the horn's top surface drops 120 mm over its 0.25 m run ...
  horn_profile: circular      # [A] ... along an arc tangent to the flat part (radius 0.32 m)

# Central section: carbon strip bonded on an aluminium carrier, as an aluminium-equivalent beam
# (E, G of aluminium; second moments transformed, carbon by E_carbon/E_al; the density makes rho A the
# real mass per length). Mass: 2.0828 kg/m x 1.45 m + 2 horns x 0.27 kg = 3.56 kg, the rigid model's strip.
central:
  material:
    E_Pa: 70.0e9              # [A] aluminium (reference modulus of the equivalent section)
    G_Pa: 26.3e9              # [A] aluminium, nu = 0.33
    density_kg_m3: 1928.5     # [A] equivalent: (3.56 kg - 0.54 kg of horns) / 1.45 m / 1.08e-3 m^2
  area_m2: 1.08e-3            # [A] 40 x 22 mm carbon (8.8e-4) + carrier walls (2.0e-4)
  I_vertical_m4: 3.2294e-7    # [C] E I_v = 22.6 kN m^2 (start 1.7e-7): mode 2, 1st vertical bending, 111.68 Hz
  I_longitudinal_m4: 8.8258e-8   # [C] E I_l = 6.18 kN m^2 (start 1.05e-7): mode 1, 1st longitudinal bending, 60.57 Hz
  torsion_constant_m4: 5.3595e-9 # [C] G J = 141 N m^2 (start 1.0e-8, an open carrier): mode 3, 1st torsion, 141.90 Hz
  # polar_moment_m4 left out: torsional inertia rho (I_v + I_l)

# Horns: a 20 x 20 mm solid aluminium bar equivalent, 0.25 m of run each (the arc's curvature is not modelled).
horn:
  material: {E_Pa: 70.0e9, G_Pa: 26.3e9, density_kg_m3: 2700.0}   # [A] aluminium
  area_m2: 4.0e-4             # [A] 20 x 20 mm: 1.08 kg/m, 0.27 kg per horn
  I_vertical_m4: 1.4285e-8    # [C] (start 1.33e-8 = a^4/12): sets mode 5, 2nd vertical bending, 240.59 Hz
  I_longitudinal_m4: 1.3184e-8   # [C] (start 1.33e-8): sets mode 4, 2nd longitudinal bending, 150.07 Hz
  torsion_constant_m4: 2.25e-8   # [A] 0.1406 a^4 for a square bar

# Suspension to the pan-head frame (both mounts together; each mount takes half).
mount:
  half_spacing_m: 0.3                # [A] mounts at z = +/- 0.3 m, as the rigid model's suspension_half_track_m
  vertical_stiffness_N_m: 4715.0     # [P] DSA380 head stiffness 9430 N/m over two strips
  longitudinal_stiffness_N_m: 20000.0  # [A] longitudinal guidance; strip sway on it at 11.8 Hz
  lateral_stiffness_N_m: 20000.0     # [A] lateral guidance; lateral sway at 11.9 Hz
  rot_x_stiffness_Nm_rad: 0.0        # [A] mounts hinged in bending ...
  rot_y_stiffness_Nm_rad: 0.0        # [A] ...
  rot_z_stiffness_Nm_rad: 20.0       # [A] pitch (twist about Z) restraint of the mounts; pitch mode 20.6 Hz

mesh:
  n_elements: 60              # [A] converged to < 0.05% for the five modes (docs/strip.md)
n_modes: 24                   # [A] fixed-interface modes kept by the Craig-Bampton reduction (Table 2 modes within 0.06 %)
