# The seed paper's rigid-flexible (hybrid) model at 350 km/h on its stitched 3D catenary (issue: seed reproduction).
# Uplift: 70 N static + the published aerodynamic law F = 0.00095 v^2 + 0.0017 v - 0.2 N (v in km/h),
# 186.8 N at 350 km/h against the EN 50367 target F_m = 0.00097 v^2 + 70 = 188.8 N.
name: seed-350-hybrid
catenary: seed
pantograph: hybrid
speed_kmh: 350.0
start_m: 25.0
end_m: 475.0
section_m: [100.0, 400.0]
band_hz: [0.0, 20.0]
solver:
  kind: modal
  dt_s: null            # the solver's own step: 1 ms modal (exact), 0.5 ms reference (docs/benchmarks.md)
  hht_alpha: -0.05
