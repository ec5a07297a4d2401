# The oracle with a 20 % scale error, as a monocular method without metric scale would
# have: ATE (SE3) grows, RTE (Sim3) stays, sim3_scale reads ~1.25.
include: gt_noisy.yaml
conf:
  scale: 0.8
