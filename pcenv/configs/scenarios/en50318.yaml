# The EN 50318 validation run (../shared/reference/en50318.md). `--set speed_kmh=300` for the second case.
name: en50318
catenary: en50318
pantograph: en50318-2mass
speed_kmh: 250.0        # [P] 250 and 300 km/h
start_m: 30.0           # [A]
end_m: 570.0            # [A]
section_m: [240.0, 360.0]   # [A] the two central spans
band_hz: [0.0, 20.0]    # [P] low-pass 20 Hz, zero phase
solver:
  kind: modal
  dt_s: null            # the solver's own step: 1 ms modal (exact), 0.5 ms reference (docs/benchmarks.md)
  hht_alpha: -0.05
