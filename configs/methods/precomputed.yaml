# Trajectories produced elsewhere (e.g. on a GPU cluster), one TUM file per sequence:
#   <root>/<dataset>/<sequence>/trajectory.txt  [+ status.json]
# Copy this file to precomputed_<method>.yaml per method whose outputs you import.
method: precomputed
conf:
  root: outputs/precomputed/droid_vo
  path: "{dataset}/{sequence}/trajectory.txt"
  format: tum
