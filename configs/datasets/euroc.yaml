# EuRoC MAV (datasets/euroc.py, key euroc). Indoor, drone, 20 Hz grey cam0.
# Paper appendix, table "EuRoC": V101-V203 (the Vicon-room sequences).
adapter: romeo_harness.datasets.euroc:EurocMav  # the registry key is this file's name
data_root: data/euroc  # holds V1_01_easy/mav0/... as unpacked from the ASL zips
sequences: [V1_01_easy, V1_02_medium, V1_03_difficult, V2_01_easy, V2_02_medium, V2_03_difficult]
camera: cam0
# DROID/DPVO (datasets.md): undistort, stride 2; DROID resizes to 512x320. Monocular, so
# cam0 is undistorted with its own K (DROID's stereo rectification is not needed).
undistort: true
resize: [512, 320]
stride: 2
