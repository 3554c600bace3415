# The seed paper's 3D stitched catenary at 350 km/h with the DSA380 3-mass pantograph (lumped model).
# Uplift: 70 N static + the published aerodynamic law (see configs/pantographs/dsa380.yaml).
name: seed-350-dsa380
catenary: seed
pantograph: dsa380
speed_kmh: 350.0
start_m: 25.0
end_m: 475.0
section_m: [100.0, 400.0]   # six central spans, clear of the start and end transients
band_hz: [0.0, 20.0]
solver:
  kind: modal
  dt_s: null            # the solver's own step: 1 ms modal (exact), 0.5 ms reference (docs/benchmarks.md)
  hht_alpha: -0.05
