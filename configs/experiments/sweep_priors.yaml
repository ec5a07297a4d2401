# `make sweep-priors`: RoMeO's claim on corrupted priors. The ORACLE mono prior (ground
# truth + noise) starts at the "good" profile (AbsRel ~0.025) and one corruption kind at a
# time is dialled from severity 0 to 1 (beyond "bad" for that kind; the values at 1 are in
# methods/priors/noise.py, CORRUPTION_AT_ONE): per-frame scale jitter, wrong-depth blobs,
# edge bleeding, low-frequency warp, global scale bias. Each point runs RoMeO-VO (the
# adaptive gate, Eq. 2), always-regularise, no-regularisation and RoMeO-VO with an ORACLE
# gate (with and without the warm-up); no depth prior (DROID-VO) runs once.
# Three bench sequences: two outdoor, cut to their first 120 frames (KITTI 90: a car at
# 10 fps, the gate decides 44-47 keyframes per run past its 12 warm-up keyframes;
# 4Seasons 2030-01-01: a car at 30 fps, grey, strong exposure sway, 16-19 keyframes) and
# one indoor (TUM desk, hand-held, all 200 frames). 81 points x 3 runs take about 45 min
# on 2 cores. RoMeO-VO logs every term of the gate (gate_diagnostics), so the report can
# score the paper's rule and the alternatives on the same keyframes.
experiment:
  name: sweep_priors
  out: outputs/sweep_priors
  synthetic: {variant: bench, seed: 0, root: outputs/synthetic_bench}
  datasets:
    - {name: kitti, sequences: ["90"], options: {max_frames: 120}}
    - {name: four_seasons, sequences: [recording_2030-01-01_12-00-00], options: {max_frames: 120}}
    # all 200 frames: the hand-held desk makes about 36 keyframes, 25 past the warm-up (the
    # office makes 11 in its first 120 frames, so the gate never decided there)
    - {name: tum_rgbd, sequences: [rgbd_dataset_freiburg1_synth_desk]}
  trials: 1
  timeout_s: 1800
  alignment: [se3, sim3]
  metrics: [ate_rmse_m, rte_rmse_m, sim3_scale, ref_path_length_m, tracking_rate_pct, fps]
  eval: {max_dt_s: 0.01, rpe_delta: 1, rpe_delta_unit: frames}
sweep:
  kinds: [jitter, blobs, edges, warp, scale]
  severities: [0.0, 0.33, 0.67, 1.0]
  corrupted_abs_rel: 0.15
  adaptive_variant: romeo_vo
  variants:
    romeo_vo: {method: romeo_vo, conf: {guidance: {regularization: adaptive, gate_diagnostics: true}}}
    romeo_always_regularize: {method: romeo_vo, conf: {guidance: {regularization: always}}}
    romeo_no_regularization: {method: romeo_vo, conf: {guidance: {regularization: never}}}
    # ORACLE diagnostic: the gate a perfect detector would be (C_i from the prior's true
    # AbsRel, after the same warm-up): separates the gate's detection from its use.
    romeo_oracle_gate: {method: romeo_vo, conf: {guidance: {regularization: oracle}}}
    # ... and without the warm-up (regularising clean priors from the first keyframe).
    romeo_oracle_gate_no_warmup:
      {method: romeo_vo, conf: {guidance: {regularization: oracle, gate_warmup_keyframes: 0}}}
  baselines:
    romeo_no_depth_prior: {method: droid_vo}
