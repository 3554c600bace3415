# The arguments each environment id sets over PantographEnv's own defaults (its signature).
# Read by pcenv/envs/presets.py when the environment classes are defined; every key must be an
# argument of PantographEnv (docs/environments.md has the whole table, generated from these).
pcenv/Pantograph-v0: {}
pcenv/DoublePantograph-v0:
  n_pantographs: 2
  n_spans: 17          # the seed-double study's line: a section of six spans for both pantographs
pcenv/PantographLite-v0:
  catenary: en50318
  pantograph_model: lumped
  speed_kmh: 250.0
