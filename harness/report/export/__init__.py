"""3D outputs of a run: fused keyframe point cloud (PLY), rerun recording, COLMAP model.

``export_run(record_dir, sequence, out_dir)`` writes all of them for one results record.
open3d, rerun and pycolmap are each imported by one module only, and only when used.
"""

from romeo_harness.report.export.record import ExportError, LoadedRecord, read_record
from romeo_harness.report.export.run import ExportConfig, ExportResult, export_run

__all__ = ["ExportConfig", "ExportError", "ExportResult", "LoadedRecord", "export_run", "read_record"]
