# DVO (published estimate) [RGB-D]: Kerl et al.'s dense RGB-D visual odometry (DVO, ICRA
# 2013; the CPU reference implementation), its released trajectory of the first 100 frames
# of TUM fr1/rpy, shipped beside the shared copy (real/tum_rgbd/estimates/
# jmstark_gpu_odometry/traj.txt.orig, PROVENANCE.md): one pose per colour image, stamped
# at its associated depth image (within 0.3 ms of the colour stamp, 9 and 11 ms for two
# of the first 30). Read, not run: a reference for what a method with metric depth gets
# on that clip, so its FPS says nothing. fr1/rpy only (the file holds no other sequence).
# ${HARNESS_SHARED_DATA}: the folder holding real/ (the Makefile and make bench-real set it).
method: precomputed
conf:
  root: "${HARNESS_SHARED_DATA}/real/tum_rgbd/estimates/jmstark_gpu_odometry"
  path: traj.txt.orig
  max_dt_s: 0.02
  sensor: rgbd
