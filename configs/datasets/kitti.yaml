# KITTI Odometry (datasets/kitti.py, key kitti). Outdoor, car, 10 Hz.
# Paper appendix, table "KITTI Odometry": sequences 00 and 03-10 (01 and 02 are not used).
adapter: romeo_harness.datasets.kitti:KittiOdometry  # the registry key is this file's name
data_root: data/kitti  # holds [dataset/]sequences/XX/ and [dataset/]poses/XX.txt
sequences: ["00", "03", "04", "05", "06", "07", "08", "09", "10"]
camera: image_2  # left colour camera; GT is moved from camera 0 to it (P2's 4th column)
# The paper runs RoMeO at 320x512 (H x W, Sec. "Efficiency"). It does not say whether the
# aspect ratio is kept; here the 1241x376 (1226x370, 1242x375) frames are resized to
# W=512, H=320 and fx, fy scale separately.
resize: [512, 320]
# DROID-SLAM's KITTI runs use every 3rd frame (datasets.md); the paper states no stride.
stride: 3
