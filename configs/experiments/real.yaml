# `make table-real`: VO on every real image sequence with ground truth in the shared data
# (${HARNESS_SHARED_DATA}: the folder holding real/ and real-sequences/, read in place;
# the Makefile sets it to ../shared/data beside the checkout). Each entry is one dataset's
# folder in real/ or real-sequences/; `present: ["*"]` runs every sequence there that loads
# with images and ground truth (harness/run/present.py), and logs why each other one is
# not run (ground truth without images, calibration alone), so a fuller or a different
# copy of the data is run as it is. Each keeps its configs/datasets/<key>.yaml
# preprocessing (KITTI and EuRoC at 512x320, TUM-RGBD undistorted to 320x240) with every
# frame (stride 1), and reads a partial copy's frames as far as its images go
# (missing_images: skip: fr1/rpy's rgb.txt lists the whole recording, the copy holds its
# first 30 images; EuRoC V1_01_easy holds the first 50 cam0 images). KITTI reads the left
# colour camera image_2 where a copy has it, else the grey image_0 (camera: auto; the
# copy of 00 in real-sequences holds image_0 only). V1_01_easy has no native ground truth
# here: it reads evo PR #746's conversion (body frame, TUM format, at camera times; T_BS is
# applied as to the native file).
name: real
out: outputs/real
datasets:
  - name: kitti
    root: "${HARNESS_SHARED_DATA}/real-sequences/kitti_odometry"
    present: ["*"]
    options: &kitti {camera: auto, stride: 1, missing_images: skip}
    methods: &monocular [droid_vo, droid_vo_xfeat, constant_velocity]
  - name: kitti
    root: "${HARNESS_SHARED_DATA}/real/kitti_odometry"
    present: ["*"]
    options: *kitti
    methods: *monocular
  - name: tum_rgbd
    root: "${HARNESS_SHARED_DATA}/real-sequences/tum_rgbd"
    present: ["*"]
    options: &every_frame {stride: 1, missing_images: skip}
    methods: &with_depth [droid_vo, droid_vo_xfeat, romeo_vo_sensor, romeo_vo_sensor_always,
                          romeo_vo_sensor_always_uniform, romeo_vo_sensor_paper_lambda,
                          constant_velocity]
  - name: tum_rgbd
    root: "${HARNESS_SHARED_DATA}/real/tum_rgbd"
    present: ["*"]
    options: *every_frame
    methods: *with_depth
  # fr1/rpy also scores a published RGB-D odometry on the same 30 frames: how far a method
  # with metric depth gets on this clip, beside the blind baseline.
  - name: tum_rgbd
    root: "${HARNESS_SHARED_DATA}/real/tum_rgbd"
    present: [rgbd_dataset_freiburg1_rpy]
    options: *every_frame
    methods: [dvo_rgbd_published]
  - name: eth3d
    root: "${HARNESS_SHARED_DATA}/real-sequences/eth3d_slam"
    present: ["*"]
    options: *every_frame
    methods: *with_depth
  - name: eth3d
    root: "${HARNESS_SHARED_DATA}/real/eth3d_slam"
    present: ["*"]
    options: *every_frame
    methods: *with_depth
  - name: euroc
    root: "${HARNESS_SHARED_DATA}/real-sequences/euroc_mav"
    present: ["*"]
    options: *every_frame
    methods: *monocular
  - name: euroc
    root: "${HARNESS_SHARED_DATA}/real/euroc_mav"
    present: ["*"]
    options: *every_frame
    sequence_options:
      V1_01_easy: {groundtruth: ../estimates/evo_pr746/V101_gt.txt}
    methods: *monocular
  - name: four_seasons
    root: "${HARNESS_SHARED_DATA}/real-sequences/fourseasons"
    present: ["*"]
    options: *every_frame
    methods: *monocular
  - name: four_seasons
    root: "${HARNESS_SHARED_DATA}/real/fourseasons"
    present: ["*"]
    options: *every_frame
    methods: *monocular
  - name: cambridge
    root: "${HARNESS_SHARED_DATA}/real-sequences/cambridge_landmarks"
    present: ["*"]
    options: *every_frame
    methods: *monocular
  - name: cambridge
    root: "${HARNESS_SHARED_DATA}/real/cambridge_landmarks"
    present: ["*"]
    options: *every_frame
    methods: *monocular
# romeo_vo_sensor (the paper's gate) and romeo_vo_sensor_always (the depth term on for
# every keyframe; romeo_vo_sensor_always_uniform: that with one weight for every depth
# instead of the sensor's disparity noise model; romeo_vo_sensor_paper_lambda: that with
# the paper's lambda for DPT) need the dataset's depth images: the TUM-RGBD and ETH3D
# entries have them.
# dvo_rgbd_published (configs/methods/dvo_rgbd_published.yaml): DVO's released fr1/rpy
# trajectory, read, not run.
methods: [droid_vo, droid_vo_xfeat, romeo_vo_sensor, romeo_vo_sensor_always,
          romeo_vo_sensor_always_uniform, romeo_vo_sensor_paper_lambda, constant_velocity,
          dvo_rgbd_published]
trials: 1
timeout_s: 3600  # per job; the slowest, XFeat on KITTI at 512x320, takes a few minutes here
alignment: [se3, sim3]
metrics: [ate_rmse_m, rte_rmse_m, completion, scale_drift, sim3_scale, ref_path_length_m,
          rpe_trans_rmse_m, rpe_rot_rmse_deg, fps]
eval:
  max_dt_s: 0.02  # TUM's association tolerance (its GT is 100 Hz; KITTI, EuRoC here: at frame times)
  rpe_delta: 1
  rpe_delta_unit: frames
