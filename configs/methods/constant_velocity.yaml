# Blind baseline: constant forward speed with a slow yaw, ignores the images.
method: constant_velocity
conf:
  speed_mps: 1.0
  yaw_rate_deg_s: 2.0
per_dataset:
  kitti: {conf: {speed_mps: 10.0, yaw_rate_deg_s: 0.5}}   # a car, not a hand-held camera
  four_seasons: {conf: {speed_mps: 10.0, yaw_rate_deg_s: 0.5}}
