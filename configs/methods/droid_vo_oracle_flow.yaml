# ORACLE: DROID-VO with ground-truth correspondences plus 0.5 px noise instead of a flow
# model. It reads GT depth and poses, so it bounds what the BA can do; never a result
# about a flow model. Needs datasets with GT depth (synthetic, TUM-RGBD, ETH3D).
method: droid_vo
conf:
  flow: {model: oracle, oracle: {noise_px: 0.5}}
