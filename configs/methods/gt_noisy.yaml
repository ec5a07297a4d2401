# ORACLE baseline (reads ground truth): GT + seeded drift and noise. For tests and
# harness checks only; never report it as a VO result. Defaults: methods/gt_noisy.py.
method: gt_noisy
conf:
  drift_sigma_m: 0.002
  drift_sigma_deg: 0.05
  pose_sigma_m: 0.002
  pose_sigma_deg: 0.05
  seed: 0
