"""The dense DROID-style VO engine: Lie groups, reprojection, bundle adjustment, flow."""
