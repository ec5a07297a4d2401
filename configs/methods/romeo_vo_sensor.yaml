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
# outweigh the measurement and the scale drifts (fr3/teddy, always regularised: Sim(3)
# scale 0.964, ATE/RTE 3.6; with 5: 1.003, 1.04, in a one-thread probe; make table-real
# runs romeo_vo_sensor_paper_lambda, the same with 0.05, beside it).
#
# use_mvs false: the MVS prior (Eq. 3) replaces a keyframe's prior depth by a plane sweep
# over three keyframes, because a monocular network's depth is worse than multi-view
# geometry; a sensor's measurement is better than both. With it, on teddy the sweep
# replaced the sensor depth on 5 of the last window's 12 keyframes, where the final depth
# was up to 4.8 times the sensor's on a quarter of the cells (interquartile range of
# depth / sensor 1.03-4.8, against 0.99-1.01 without it).
method: romeo_vo
conf:
  mono:
    model: sensor
  oracle_fallback: false
  guidance:
    lam: 5.0
    use_mvs: false
