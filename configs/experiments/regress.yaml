# The regression gate's experiment (make regress; baseline in configs/regress/).
# Deterministic methods only: every number must reproduce exactly on any machine.
name: regress
out: outputs/regress
synthetic: {variant: tiny, seed: 0, root: outputs/synthetic}
methods: [gt_noisy, gt_noisy_scaled, constant_velocity]
trials: 1
timeout_s: 300
alignment: [se3, sim3]
metrics: [ate_rmse_m, rte_rmse_m, sim3_scale, rpe_trans_rmse_m, rpe_rot_rmse_deg, tracking_rate_pct]
