# TUM RGB-D (datasets/tum_rgbd.py, key tum_rgbd). Indoor, handheld Kinect, 30 Hz.
# Paper appendix, table "TUM-RGBD": the nine fr1 sequences.
adapter: romeo_harness.datasets.tum_rgbd:TumRgbd  # the registry key is this file's name
data_root: data/tum_rgbd  # holds rgbd_dataset_freiburg1_*/ folders as downloaded
sequences:
  - rgbd_dataset_freiburg1_360
  - rgbd_dataset_freiburg1_desk
  - rgbd_dataset_freiburg1_desk2
  - rgbd_dataset_freiburg1_floor
  - rgbd_dataset_freiburg1_plant
  - rgbd_dataset_freiburg1_room
  - rgbd_dataset_freiburg1_rpy
  - rgbd_dataset_freiburg1_teddy
  - rgbd_dataset_freiburg1_xyz
# DROID-SLAM's TUM convention (datasets.md): undistort with K, resize 640x480 -> 352x256,
# crop 16 columns and 8 rows per side -> 320x240 (the paper's "240*320 at TUM-RGBD").
undistort: true
resize: [352, 256]
crop: {left: 16, right: 16, top: 8, bottom: 8}
stride: 2
