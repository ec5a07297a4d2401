# Every baseline on every sequence of the tiny synthetic suite (generated first).
name: synthetic_smoke
out: outputs/synthetic_smoke
synthetic: {variant: tiny, seed: 0, root: outputs/synthetic}
# datasets omitted: every dataset the suite generates, all of its sequences
methods: [gt_noisy, gt_noisy_scaled, constant_velocity]
trials: 3
timeout_s: 600
alignment: [se3, sim3]
metrics: [ate_rmse_m, rte_rmse_m, sim3_scale, rpe_trans_rmse_m, rpe_rot_rmse_deg, tracking_rate_pct, fps]
eval:
  max_dt_s: 0.01
  rpe_delta: 1
  rpe_delta_unit: frames
