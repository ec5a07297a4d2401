# RoMeO-VO with the sensor depth prior: the dataset's own depth images (TUM-RGBD's Kinect,
# ETH3D), unchanged, invalid pixels masked (methods/priors/sensor_depth.py). A real
# measurement, privileged input, not an ORACLE: tables label it [SENSOR DEPTH]. Needs a
# dataset that ships depth; the flow is DROID-VO's DIS.
#
# lam: the depth term's weight is an inverse variance, so it follows the prior's noise.
# The paper's 0.05 is for DPT-Hybrid, whose relative depth error is about 10 % (AbsRel
# 0.110 on NYUv2); a structured-light sensor's is about 1 % at 1-3 m (random error and
# disparity quantisation of the Kinect, Khoshelham & Elberink 2012). Scaled by that
# variance ratio: 0.05 * (0.10 / 0.01)^2 = 5. With the paper's 0.05 the flow terms
# outweigh the measurement and the scale drifts (make table-real, fr3/teddy, always
# regularised, the prior averaged over 8x8 blocks: Sim(3) scale 0.965, ATE/RTE 3.17 with
# 0.05; 1.012 and 1.45 with 5; read at centres, as below: 0.970 and 2.96 with 0.05, 1.009
# and 1.30 with 5; the romeo_vo_sensor_paper_lambda row is the 0.05 run).
#
# use_mvs false: the MVS prior (Eq. 3) replaces a keyframe's prior depth by a plane sweep
# over three keyframes, because a monocular network's depth is worse than multi-view
# geometry; a sensor's measurement is better than both. With it (probes at the native
# 640x480), 4 of the final window's 12 keyframes at lambda 0.05, and 6 at 0.5, ended with
# depths 3.6-5.2 times the sensor's at the upper quartile of their cells; without it, at
# lambda 5, every keyframe's upper quartile was 1.002-1.010.
#
# prior_sampling centre: the sensor's depth read at each grid cell's centre, where the flow
# is read, not averaged over the cell's 8x8 block: a sensor's depth image is sharp, and a
# block across a depth edge mixes two surfaces (methods/romeo/guidance.py).
#
# prior_noise disparity: a structured-light sensor measures disparity, so its noise is
# constant in inverse depth and grows as depth squared in metres (about 1.5 mm at 1 m,
# 4 cm at 5 m for the Kinect, Khoshelham & Elberink 2012). The term's weight falls with
# it, lam (1 m / d)^4, lam being the weight at 1 m, where the ~1 % above holds. Uniform in
# metres, fr3/teddy's background (beyond 1.8 m, median 4.2 m, 58 % of the cells with
# depth) counts as much per metre of error as the teddy at 0.8 m while being a median 27
# times noisier, and sets the scale: on teddy, always regularised, the Sim(3) scale is
# 1.009 with lam 2.5, 5 and 10 alike (ATE/RTE 1.30-1.31), 0.991, 0.993 and 1.001 with this
# model (1.25, 1.19, 1.00; probes). The image motion under the mocap's translation agrees: fitting a depth scale to
# DIS's flow per edge i -> i + 10, the near cells (< 1 m) give 1.005 and the far ones
# (> 1.8 m) 1.03, poorly held by their small parallax (1.13 at i -> i + 20).
method: romeo_vo
conf:
  mono:
    model: sensor
  oracle_fallback: false
  guidance:
    lam: 5.0
    use_mvs: false
    prior_sampling: centre
    prior_noise: disparity
